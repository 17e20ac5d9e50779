# evalt on a recording of each format (tests/io/recordings/recording_fixture_writer.cpp writes
# them, with the events each must give): `info` (exit 0, the format named, `--json` parses),
# `convert` to AEDAT4 and back to CSV (every event as encoded), a bag into a folder, and the
# errors: a cut file (exit 2, one line naming the file and a byte, no output), a missing topic,
# two candidate topics. With PYTHON, the .db3 flight of tests/io/bags/write_db3_flight.py too.
string(REPLACE "|" ";" RUNNER_LIST "${RUNNER}")
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${RUNNER_LIST} ${FIXTURES} ${WORK}/in RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "recording_fixture_writer failed: ${rc}")
endif()

function(evalt_run out_rc out_stdout out_stderr)
  execute_process(COMMAND ${RUNNER_LIST} ${EVALT} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${out_rc} ${rc} PARENT_SCOPE)
  set(${out_stdout} "${out}" PARENT_SCOPE)
  set(${out_stderr} "${err}" PARENT_SCOPE)
endfunction()

# Exit 2, exactly one line on stderr matching `regex`, and `output` not written.
function(expect_error name regex output)
  evalt_run(rc out err ${ARGN})
  string(REGEX MATCHALL "\n" newlines "${err}")
  list(LENGTH newlines lines)
  if(NOT rc EQUAL 2 OR NOT lines EQUAL 1 OR NOT err MATCHES "${regex}")
    message(SEND_ERROR "${name}: rc=${rc} (want 2, one line matching ${regex})\nstderr: ${err}")
  endif()
  if(output AND EXISTS "${output}")
    message(SEND_ERROR "${name}: ${output} was written")
  endif()
endfunction()

set(IN ${WORK}/in)
set(formats
  davis240.aedat aedat2.0 davis346.aedat aedat2.0 davis346_31.aedat aedat3.1 evt2.raw evt2.0 evt21.raw evt2.1
  evt3.raw evt3.0 cd.dat dat dvs.bag ros1-bag dvs.mcap mcap events.csv csv)
if(PYTHON)
  execute_process(COMMAND ${PYTHON} ${DB3_WRITER} ${WORK}/db3 RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "write_db3_flight.py failed: ${rc}")
  endif()
  file(COPY_FILE ${WORK}/db3/flight.db3 ${IN}/flight.db3)
  # The expected events as CSV (convert's layout) from the writer's list.
  file(READ ${WORK}/db3/flight_db3.events.csv csv)
  string(REGEX REPLACE "\n$" "" csv "${csv}")
  file(WRITE ${IN}/flight.db3.expected.csv "${csv}\n")
  list(APPEND formats flight.db3 ros2-sqlite)
else()
  message(STATUS "no python3: the .db3 cases are left out")
endif()

list(LENGTH formats n)
math(EXPR last "${n} - 1")
foreach(i RANGE 0 ${last} 2)
  math(EXPR j "${i} + 1")
  list(GET formats ${i} name)
  list(GET formats ${j} format)
  evalt_run(rc out err info ${IN}/${name})
  if(NOT rc EQUAL 0 OR NOT out MATCHES "format: +${format}[,\n]")
    message(SEND_ERROR "info ${name}: rc=${rc}, want format ${format}\n${out}${err}")
  endif()
  evalt_run(rc out err info --json ${IN}/${name})
  if(rc EQUAL 0)
    string(JSON got ERROR_VARIABLE json_error GET "${out}" format)
  endif()
  if(NOT rc EQUAL 0 OR json_error OR NOT got STREQUAL format)
    message(SEND_ERROR "info --json ${name}: rc=${rc}, format '${got}' (want ${format}) ${json_error}\n${out}${err}")
  endif()
  evalt_run(rc out err convert ${IN}/${name} ${WORK}/${name}.aedat4)
  if(rc EQUAL 0)
    evalt_run(rc out err convert ${WORK}/${name}.aedat4 ${WORK}/${name}.back.csv)
  endif()
  if(NOT rc EQUAL 0)
    message(SEND_ERROR "convert ${name}: rc=${rc}\n${err}")
    continue()
  endif()
  file(READ ${WORK}/${name}.back.csv got_csv)
  file(READ ${IN}/${name}.expected.csv want_csv)
  if(NOT got_csv STREQUAL want_csv)
    message(SEND_ERROR "convert ${name} to AEDAT4 and back to CSV: the events differ from those encoded")
  endif()
endforeach()

# A bag into a folder.
evalt_run(rc out err convert ${IN}/dvs.bag ${WORK}/bag_folder/)
if(NOT rc EQUAL 0 OR NOT EXISTS ${WORK}/bag_folder/events.aedat4)
  message(SEND_ERROR "convert dvs.bag DIR/: rc=${rc}\n${out}${err}")
endif()
if(PYTHON)
  evalt_run(rc out err convert ${IN}/flight.db3 ${WORK}/db3_folder/)
  foreach(f events.aedat4 imu.csv poses.csv)
    if(NOT rc EQUAL 0 OR NOT EXISTS ${WORK}/db3_folder/${f})
      message(SEND_ERROR "convert flight.db3 DIR/: rc=${rc}, ${f}\n${out}${err}")
    endif()
  endforeach()
  file(STRINGS ${WORK}/db3_folder/imu.csv imu_lines)
  file(STRINGS ${WORK}/db3_folder/poses.csv pose_lines)
  list(LENGTH imu_lines imu_n)
  list(LENGTH pose_lines pose_n)
  if(NOT imu_n EQUAL 61 OR NOT pose_n EQUAL 31)
    message(SEND_ERROR "flight.db3 folder: ${imu_n} IMU lines, ${pose_n} pose lines (want 61, 31 with headers)")
  endif()
endif()

# Cut files: exit 2, one line naming the file and a byte, no output; with --salvage, what is
# whole, and a warning.
foreach(name davis240.aedat davis346.aedat davis346_31.aedat evt2.raw evt21.raw evt3.raw cd.dat dvs.bag dvs.mcap)
  expect_error(cut_${name} "cut_${name}: byte [0-9]+: " ${WORK}/cut_${name}.aedat4
               convert ${IN}/cut_${name} ${WORK}/cut_${name}.aedat4)
  expect_error(info_cut_${name} "cut_${name}: byte [0-9]+: " "" info ${IN}/cut_${name})
endforeach()
evalt_run(rc out err convert --salvage ${IN}/cut_dvs.mcap ${WORK}/cut_dvs.mcap.csv)
if(NOT rc EQUAL 0 OR NOT err MATCHES "warning: .*cut_dvs\\.mcap: .*truncated file")
  message(SEND_ERROR "cut_dvs.mcap --salvage: rc=${rc}, want 0 and a warning\n${err}")
endif()
if(PYTHON)
  # A .db3 cut off: SQLite names no byte, so the file is named.
  execute_process(COMMAND ${PYTHON} -c "import sys; d = open(sys.argv[1], 'rb').read(); open(sys.argv[2], 'wb').write(d[:len(d) * 2 // 3])"
                          ${IN}/flight.db3 ${IN}/cut_flight.db3)
  expect_error(cut_flight.db3 "cut_flight\\.db3: " ${WORK}/cut_flight.db3.aedat4
               convert ${IN}/cut_flight.db3 ${WORK}/cut_flight.db3.aedat4)
endif()

# Topics: one named that is not there; two candidates and no flag.
expect_error(missing_topic "no topic /nope in .*dvs\\.bag" ${WORK}/missing.aedat4
             convert --events-topic /nope ${IN}/dvs.bag ${WORK}/missing.aedat4)
expect_error(missing_topic_info "no topic /nope in .*dvs\\.mcap" "" info --events-topic /nope ${IN}/dvs.mcap)
expect_error(two_topics "two_event_topics\\.bag has 2 events topics: /dvs/events .*, /dvs2/events .*--events-topic"
             ${WORK}/two.aedat4 convert ${IN}/two_event_topics.bag ${WORK}/two.aedat4)
evalt_run(rc out err convert --events-topic /dvs2/events ${IN}/two_event_topics.bag ${WORK}/two.csv)
if(NOT rc EQUAL 0)
  message(SEND_ERROR "two topics with --events-topic: rc=${rc}\n${err}")
endif()
