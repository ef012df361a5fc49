# Speed-accuracy resolution sweep (bench/sweep/, issue 9): arithmetic of the Richardson extrapolation, observed
# order, thresholds and Pareto front on manufactured sequences, plus the job wrapper and the report on fake
# drivers and synthetic results (no simulation). Debian's interpreter: numpy, h5py and matplotlib come from apt.
add_test(NAME sweep_lib
         COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/bench/sweep -p "test_*.py" -v)
set_tests_properties(sweep_lib PROPERTIES
                     LABELS "validation"
                     ENVIRONMENT "MPLBACKEND=Agg"
                     TIMEOUT 120)

# The one command's job list (--dry-run: nothing is run, no driver needed): 2 scenes x 3 models x 7 resolutions,
# each line one driver invocation with --threads 1.
add_test(NAME sweep_dry_run
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/bench/sweep/sweep.py --dry-run
                 --driver ${PROJECT_BINARY_DIR}/drivers/cutcompare --out ${PROJECT_BINARY_DIR}/sweep_dry_run)
set_tests_properties(sweep_dry_run PROPERTIES
                     LABELS "validation"
                     PASS_REGULAR_EXPRESSION "# 42 jobs"
                     TIMEOUT 60)
