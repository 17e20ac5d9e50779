# Contract tests: run the built evalt binary as a user or a script would.
set(EVALT_BIN $<TARGET_FILE:evalt_cli>)
set(CLI_DIR ${CMAKE_CURRENT_SOURCE_DIR})
# Cross builds run the binary under the toolchain's emulator (qemu-aarch64); the scripts get
# it as a list separated by '|' so that it survives the command line.
string(REPLACE ";" "|" EVALT_RUNNER "${CMAKE_CROSSCOMPILING_EMULATOR}")

add_test(NAME cli_help COMMAND evalt_cli --help)
set_tests_properties(cli_help PROPERTIES PASS_REGULAR_EXPRESSION "info")

add_test(NAME cli_contract
  COMMAND ${CMAKE_COMMAND} -DEVALT=${EVALT_BIN} "-DRUNNER=${EVALT_RUNNER}" -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work
          -DDATA=${PROJECT_SOURCE_DIR}/data
          -P ${CLI_DIR}/cli_contract_test.cmake)

# End to end: simulate a short flight, run the pipeline, check the report and the trace; then
# every bad input of the contract: exit 2, one line, no partial output.
add_test(NAME cli_end_to_end
  COMMAND ${CMAKE_COMMAND} -DEVALT=${EVALT_BIN} "-DRUNNER=${EVALT_RUNNER}" -DWORK=${CMAKE_CURRENT_BINARY_DIR}/e2e
          -DDATA=${PROJECT_SOURCE_DIR}/data -P ${CLI_DIR}/cli_end_to_end_test.cmake)
set_tests_properties(cli_end_to_end PROPERTIES TIMEOUT 300)

# SIGINT and SIGTERM remove the partial output and exit 130 and 143.
find_program(BASH bash)
if(BASH AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME cli_interrupt COMMAND ${BASH} ${CLI_DIR}/interrupt_test.sh ${EVALT_BIN} ${CMAKE_CURRENT_BINARY_DIR}/interrupt)
  set_tests_properties(cli_interrupt PROPERTIES TIMEOUT 120)
  # evalt study on data/studies/smoke.yaml: exact results, resuming, --emit-jobs and --collect.
  add_test(NAME cli_study COMMAND ${BASH} ${CLI_DIR}/study_test.sh ${EVALT_BIN} ${PROJECT_SOURCE_DIR}/data/studies/smoke.yaml
                                  ${CMAKE_CURRENT_BINARY_DIR}/study)
  set_tests_properties(cli_study PROPERTIES TIMEOUT 300)
endif()

# Every recording format through the binary: info, convert to AEDAT4 and back, a bag into a
# folder, cut files and topic errors (tests/cli/recordings_cli_test.cmake).
find_package(Python3 COMPONENTS Interpreter)
add_test(NAME cli_recordings
  COMMAND ${CMAKE_COMMAND} -DEVALT=${EVALT_BIN} "-DRUNNER=${EVALT_RUNNER}" -DWORK=${CMAKE_CURRENT_BINARY_DIR}/recordings
          -DFIXTURES=$<TARGET_FILE:recording_fixture_writer> -DPYTHON=${Python3_EXECUTABLE}
          -DDB3_WRITER=${PROJECT_SOURCE_DIR}/tests/io/bags/write_db3_flight.py
          -P ${CLI_DIR}/recordings_cli_test.cmake)
set_tests_properties(cli_recordings PROPERTIES TIMEOUT 120)
