# Study runner (bench/study/, issue 19) and the speed-accuracy resolution sweep on it (issue 9).
# Debian's interpreter: numpy, h5py and matplotlib come from apt.
#
# study_lib: the study file (grid, exclude, set), outcomes (only completed jobs are counted), confidence-
# interval columns when the run files carry them, resume, signal forwarding (one SIGTERM reaches the driver
# whether the engine signals the wrapper or the whole job), collect while jobs run, the Slurm script, table
# comparison -- on a fake driver; and the sweep's arithmetic (Richardson extrapolation, observed order,
# thresholds, Pareto front) on manufactured sequences plus its report on synthetic results. No simulation.
add_test(NAME study_lib
         COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/bench/study -p "test_*.py" -v)
set_tests_properties(study_lib PROPERTIES
                     LABELS "validation;study"
                     ENVIRONMENT "MPLBACKEND=Agg"
                     TIMEOUT 600)

# The sweep's job list (--dry-run: nothing is run, no driver needed): 2 scenes x 3 models x 7 resolutions,
# each line one driver invocation with --threads 1.
add_test(NAME sweep_dry_run
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/bench/study/sweep.py --dry-run
                 --driver ${PROJECT_BINARY_DIR}/drivers/cutcompare --out ${PROJECT_BINARY_DIR}/sweep_dry_run)
set_tests_properties(sweep_dry_run PROPERTIES
                     LABELS "validation;study"
                     PASS_REGULAR_EXPRESSION "# 42 jobs"
                     TIMEOUT 60)

# The real Slurm engine on a one-node cluster started by the test (munged, slurmctld, slurmd as root in a
# temporary directory; .ci/setup installs slurm-wlm, munge and parallel): 4 tiny runs (resolution 4,
# 0.01 ms) as an array give the GNU parallel engine's table; scancel + resubmission continues bit-identically;
# an exit-3 job is listed as unstable; the collector run meanwhile changes nothing. ~2 min on 2 cores.
# Where Slurm cannot start (not root, packages missing) it reports SKIPPED (exit 77) with the reason.
add_test(NAME study_slurm
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/study/slurm_engine.sh ${PROJECT_BINARY_DIR}/drivers/cutcompare
                 ${PROJECT_BINARY_DIR}/study_slurm)
set_tests_properties(study_slurm PROPERTIES
                     LABELS "slurm;study"
                     SKIP_RETURN_CODE 77
                     TIMEOUT 900)
