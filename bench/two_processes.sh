#!/bin/bash
# What the host gives two independent processes (issue 18): one bench_solver on 1 thread alone, then two
# copies at once, twice; prints M particle-steps/s. If two copies reach ~2x one, the host does not bound the
# solver's 1 -> 2 thread speed-up. Usage: bench/two_processes.sh [path/to/bench_solver]
B=${1:-build/bench/bench_solver}
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
F='side:100/threads:1/skin_pct:20/order:0/pairs:1/'
for r in 1 2; do
  echo "alone: $($B --benchmark_filter=$F --benchmark_min_time=3 --benchmark_format=json | /usr/bin/python3 -c 'import json,sys; print("%.3f"%(json.load(sys.stdin)["benchmarks"][0]["particle_steps/s"]/1e6))')"
  ( $B --benchmark_filter=$F --benchmark_min_time=3 --benchmark_format=json > $T/c1.json ) &
  ( $B --benchmark_filter=$F --benchmark_min_time=3 --benchmark_format=json > $T/c2.json ) &
  wait
  echo "two at once: $(for c in 1 2; do /usr/bin/python3 -c 'import json,sys; print("%.3f"%(json.load(open(sys.argv[1]))["benchmarks"][0]["particle_steps/s"]/1e6))' $T/c$c.json; done | tr '\n' ' ')"
done
