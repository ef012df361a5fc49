file(GLOB CC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${CC_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE cc_drivers benchmark::benchmark)
endforeach()
# bench_host includes neither FCL nor Eigen: it gets the solver's instruction set, so that its arithmetic
# roof (BM_FlopRoof) and its stream are the vector code the solver runs
target_compile_options(bench_host PRIVATE ${CC_ISA_FLAG})
