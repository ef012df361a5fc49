# issue 6: golden force-curve regression and thread determinism (Python: Debian /usr/bin/python3 with
# numpy + h5py). One CTest entry per golden so that `ctest -j2` runs two single-threaded cases side by
# side. Goldens are never regenerated here: see tests/regression/README.md for `--regenerate`.
set(CC_REGRESS ${CMAKE_CURRENT_SOURCE_DIR}/regression/regress.py)
add_test(NAME regression_selftest COMMAND /usr/bin/python3 ${CC_REGRESS} --self-test)
set_tests_properties(regression_selftest PROPERTIES LABELS "regression" TIMEOUT 120)
foreach(case orthogonal_sph orthogonal_fem_cf0 orthogonal_fem_cf0.17
             rotational_sph rotational_fem_cf0 rotational_fem_cf0.17)
  add_test(NAME regression_${case}
           COMMAND /usr/bin/python3 ${CC_REGRESS} --driver $<TARGET_FILE:cutcompare> --case ${case})
  set_tests_properties(regression_${case} PROPERTIES LABELS "regression" TIMEOUT 900 PROCESSORS 1)
endforeach()

set(CC_DETERMINISM ${CMAKE_CURRENT_SOURCE_DIR}/determinism/determinism.py)
foreach(case orthogonal_sph orthogonal_fem_cf0.17 rotational_sph rotational_fem_cf0.17
             orthogonal_sph_conduction orthogonal_fem_cf0.17_conduction orthogonal_fem_cf0.17_jc
             orthogonal_sph_mixed orthogonal_fem_cf0.17_mixed rotational_fem_cf0.17_mixed
             orthogonal_fem_cf0.17_mixed_half)
  add_test(NAME determinism_${case}
           COMMAND /usr/bin/python3 ${CC_DETERMINISM} --driver $<TARGET_FILE:cutcompare> --case ${case})
  set_tests_properties(determinism_${case} PROPERTIES LABELS "determinism" TIMEOUT 900 PROCESSORS 2)
endforeach()
# issue 33: a periodic 3D slab against 2D plane strain at resolution 4 (SPH.NO.F, FE CF 0.17; forces per unit
# width within 2 % on the 95 % intervals). About 20 CPU minutes: labels 3d and full (not in the default suite).
add_test(NAME periodic_slab
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression/periodic_slab.py --driver $<TARGET_FILE:cutcompare>)
set_tests_properties(periodic_slab PROPERTIES LABELS "3d;full" TIMEOUT 5400 PROCESSORS 2)
