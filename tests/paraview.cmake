# issue 15: the output opened by the real client. pvpython (Debian paraview + python3-paraview) reads one
# orthogonal FE, one orthogonal SPH.NO.F and one rotational output with XDMFReader, Xdmf3ReaderS,
# Xdmf3ReaderT and OpenDataFile's choice; the values are compared with h5py's. Without pvpython the
# script exits 77 and CTest reports the test as skipped (never as passed).
add_test(NAME paraview_readers
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paraview/test_paraview_readers.py
                 --driver $<TARGET_FILE:cutcompare>)
set_tests_properties(paraview_readers PROPERTIES LABELS "paraview" TIMEOUT 600 PROCESSORS 2
                     SKIP_RETURN_CODE 77)
# issue 33: the 3-D output (3 x 4 x 5 lattice, six-component stress, extruded tool as a triangle surface),
# written by the GoogleTest Output3d.FrameLayoutValuesUnitsAndToolSurface into the script's directory and read
# with the same four readers, and two real 3D driver runs (SPH.NO.F, FE); skipped (77) without pvpython.
add_test(NAME paraview_readers_3d
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paraview/test_paraview_readers_3d.py
                 --writer $<TARGET_FILE:drivers_test_output> --driver $<TARGET_FILE:cutcompare>)
set_tests_properties(paraview_readers_3d PROPERTIES LABELS "paraview" TIMEOUT 300 SKIP_RETURN_CODE 77)
# issue 33: ParaView draws a 3-D run: pvpython under xvfb-run renders two short 3D driver runs (FE, SPH.NO.F),
# everything and the particles alone, and the pixels show the particles and the tool's triangle surface (a copy
# of the .xmf without the tool grid is the control); skipped (77) without pvpython or xvfb-run.
add_test(NAME paraview_render_3d
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paraview/test_paraview_render_3d.py
                 --driver $<TARGET_FILE:cutcompare>)
set_tests_properties(paraview_render_3d PROPERTIES LABELS "paraview" TIMEOUT 300 PROCESSORS 2 SKIP_RETURN_CODE 77)
