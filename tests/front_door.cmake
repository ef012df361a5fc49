# The front door (tests/front_door/check_front_door.py): the README's size and history, its test command
# against .ci/run, docs/cli.md against the option table and --help, --help's width and exit codes,
# --version's commit, and the README's main command run twice (small resolution: about 10-20 s).
set(CC_FRONT_DOOR /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/front_door/check_front_door.py
    --driver $<TARGET_FILE:cutcompare> --cli-doc $<TARGET_FILE:cutcompare-cli-doc> --source ${PROJECT_SOURCE_DIR})
foreach(part Readme CliDoc Terminal Rerun)
  string(TOLOWER ${part} lower)
  add_test(NAME front_door_${lower} COMMAND ${CC_FRONT_DOOR} ${part})
  set_tests_properties(front_door_${lower} PROPERTIES LABELS "front_door" TIMEOUT 300)
endforeach()
