# sph: the solver. Depends on nothing else of the project.
cc_folder_library(cc_sph)
target_link_libraries(cc_sph ${CC_VIS} OpenMP::OpenMP_CXX)
# The hot loops are here: built for the ISA level chosen in the top-level CMakeLists.txt.
if(CC_ISA_FLAG)
  target_compile_options(cc_sph PRIVATE ${CC_ISA_FLAG})
endif()
# The cluster pair loop clears 1 KiB of lane sums per particle (a fixed-size memset): GCC's generic x86
# tuning does that with `rep stosq`, whose start-up cost was ~4 % of the loop on this project's machines
# (docs/performance.md, session 10); vector stores instead, where the compiler has the option. Code
# generation only: no result bit changes.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mmemset-strategy=vector_loop:4096:noalign,libcall:-1:noalign" CC_HAS_MEMSET_STRATEGY)
if(CC_HAS_MEMSET_STRATEGY)
  set_source_files_properties(solver_pairs.cpp PROPERTIES COMPILE_OPTIONS
                              "-mmemset-strategy=vector_loop:4096:noalign,libcall:-1:noalign")
endif()
