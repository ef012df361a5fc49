# The default SPH.NO.F configuration stays steady over a 0.4 ms cut (tests/steady/steady.py: the Fc means of
# 0.2-0.3 and 0.3-0.4 ms within 5 %, and the driver's `steady` verdict yes). Resolution 6, 2 threads.
add_test(NAME steady_sph_default
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/steady/steady.py --driver $<TARGET_FILE:cutcompare>)
set_tests_properties(steady_sph_default PROPERTIES LABELS "steady" TIMEOUT 1800 PROCESSORS 2)
