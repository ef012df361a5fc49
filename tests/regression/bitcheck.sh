#!/bin/bash
# Bit identity of two driver builds (a refactoring that must change no result, e.g. the 3D steps of
# issue 33): ten short configurations (both scenes and tool models, mixed precision, the half and full
# lists, Wendland, gradient correction, conduction, Johnson-Cook with damage) run with each build; every
# dataset of /force and every frame's x_m and p_Pa must be equal byte for byte, and the exit codes too.
#   bash tests/regression/bitcheck.sh OLD/cutcompare build/drivers/cutcompare /tmp/bitcheck
# Prints one line per case (OK or DIFF with the datasets) and exits 1 if any differs. About a minute on
# 2 cores. Needs /usr/bin/python3 with h5py (python3-h5py).
OLD=$1; NEW=$2; D=$3; mkdir -p $D
cases=(
 "--scene orthogonal --tool sph --resolution 6 --t-end-ms 0.03"
 "--scene orthogonal --tool fem --cf 0.17 --resolution 6 --t-end-ms 0.03"
 "--scene rotational --tool sph --resolution 5 --t-end-ms 0.03"
 "--scene rotational --tool fem --cf 0 --resolution 5 --t-end-ms 0.03"
 "--scene orthogonal --tool fem --cf 0.17 --resolution 6 --t-end-ms 0.03 --precision mixed"
 "--scene orthogonal --tool sph --resolution 6 --t-end-ms 0.03 --pair-list half"
 "--scene orthogonal --tool sph --resolution 6 --t-end-ms 0.03 --pair-list full --kernel wendland"
 "--scene orthogonal --tool sph --resolution 6 --t-end-ms 0.03 --gradient-correction"
 "--scene orthogonal --tool fem --cf 0.17 --resolution 6 --t-end-ms 0.03 --thermal conduction"
 "--scene orthogonal --tool fem --cf 0.17 --resolution 6 --t-end-ms 0.03 --material jc --damage jc"
)
k=0; fail=0
for c in "${cases[@]}"; do
  k=$((k+1))
  $OLD $c --threads 2 --frames 1 --quiet --overwrite --out $D/old$k.h5 >/dev/null 2>&1; ro=$?
  $NEW $c --threads 2 --frames 1 --quiet --overwrite --out $D/new$k.h5 >/dev/null 2>&1; rn=$?
  r=$(/usr/bin/python3 - $D/old$k.h5 $D/new$k.h5 <<'PY'
import sys,h5py,numpy as np
a=h5py.File(sys.argv[1]);b=h5py.File(sys.argv[2])
bad=[]
def walk(name,obj):
    if isinstance(obj,h5py.Dataset) and ('force' in name or name.endswith('x_m') or name.endswith('p_Pa')):
        if name not in b: bad.append('missing '+name); return
        x=obj[()]; y=b[name][()]
        if x.shape!=y.shape or x.tobytes()!=y.tobytes(): bad.append(name)
a.visititems(walk)
print('OK' if not bad else 'DIFF '+' '.join(bad[:5]))
PY
)
  echo "case $k rc $ro/$rn: $r :: $c"; [[ $r == OK && $ro == $rn ]] || fail=1
done
exit $fail
