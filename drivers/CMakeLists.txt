# drivers: scenes, CLI/TOML options, output writers, chip metrics, comparison table, main.
cc_folder_library(cc_drivers ${CMAKE_BINARY_DIR}/generated ${HDF5_INCLUDE_DIRS})
target_link_libraries(cc_drivers ${CC_VIS} cc_sph cc_contact cc_fem CLI11::CLI11 ${HDF5_LIBRARIES}
                      tomlplusplus::tomlplusplus)
# the source tree's git commit, for the output's provenance (regenerated at every build, see the script)
add_custom_target(cc_git_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/cutcompare_git.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/cutcompare_git.hpp
  COMMENT "git commit for the output provenance" VERBATIM)
add_dependencies(cc_drivers cc_git_commit)
add_executable(cutcompare main.cpp)
target_link_libraries(cutcompare PRIVATE cc_drivers)
# docs/cli.md from the option table (the test front_door_cli_doc compares the two)
add_executable(cutcompare-cli-doc cli_doc/main.cpp)
target_link_libraries(cutcompare-cli-doc PRIVATE cc_drivers)
