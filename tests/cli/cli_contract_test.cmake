# Runs the evalt binary on good and bad inputs and checks the contract: exit codes, one-line
string(REPLACE "|" ";" RUNNER_LIST "${RUNNER}")  # the emulator of a cross build, else empty
# errors naming file and line, output contents.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(failures 0)

function(expect_run name expected_rc stdout_regex stderr_regex)
  execute_process(COMMAND ${RUNNER_LIST} ${EVALT} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(ok TRUE)
  if(NOT rc EQUAL expected_rc)
    set(ok FALSE)
  endif()
  if(stdout_regex AND NOT out MATCHES "${stdout_regex}")
    set(ok FALSE)
  endif()
  if(stderr_regex AND NOT err MATCHES "${stderr_regex}")
    set(ok FALSE)
  endif()
  if(expected_rc EQUAL 2)
    string(REGEX MATCHALL "\n" newlines "${err}")
    list(LENGTH newlines lines)
    if(NOT lines EQUAL 1)
      set(ok FALSE)
    endif()
  endif()
  if(NOT ok)
    message(SEND_ERROR "${name}: rc=${rc} (want ${expected_rc})\nstdout: ${out}\nstderr: ${err}")
  endif()
endfunction()

file(WRITE ${WORK}/good.csv "t,x,y,p\n1000000,3,4,1\n1500000,9,2,0\n3000000,0,7,1\n")
file(WRITE ${WORK}/good.txt "1.0 3 4 1\n1.5 9 2 0\n")
file(WRITE ${WORK}/bad.csv "t,x,y,p\n1000000,3,4,1\n1000001,oops,4,1\n")
file(WRITE ${WORK}/backwards.csv "t,x,y,p\n5000000,3,4,1\n1000000,3,4,1\n")

expect_run(info_csv 0 "events: +3 \\(2 ON\\)" "" info ${WORK}/good.csv)
expect_run(info_txt 0 "format: +txt" "" info ${WORK}/good.txt)
expect_run(info_json 0 "\"events\": 3," "" info --json ${WORK}/good.csv)
expect_run(info_bad_line 2 "" "bad.csv:3: bad x" info ${WORK}/bad.csv)
expect_run(info_backwards 2 "" "backwards.csv:3: timestamp 1000000 us goes back" info ${WORK}/backwards.csv)
expect_run(info_missing 2 "" "absent.csv: cannot open" info ${WORK}/absent.csv)
expect_run(unknown_option 2 "" "evalt: " info --no-such-flag ${WORK}/good.csv)
expect_run(unknown_command 2 "" "evalt: " frobnicate)
expect_run(version 0 "evalt 0\\.1\\.0" "" --version)
# No command at all is a usage error: the help goes to stderr, exit 2.
execute_process(COMMAND ${RUNNER_LIST} ${EVALT} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "Subcommands:")
  message(SEND_ERROR "no arguments: rc=${rc} (want 2 and the help on stderr)\n${err}")
endif()
# A binary file where text is expected: its bytes are escaped, the message stays one line.
set(ULOG ${DATA}/px4-fixedwing-ulog/log_52_2021-5-22-12-42-56.ulg)
file(COPY_FILE ${ULOG} ${WORK}/binary.csv)
expect_run(binary_as_events 2 "" "\\\\x[0-9a-f][0-9a-f]" info ${WORK}/binary.csv)

# PX4 ULog: info (text and JSON), convert into a flight folder's sensor CSVs, a cut-off log.
expect_run(info_ulog 0 "FW_AIRSPD_TRIM: 15.*gps: 62 samples, fix type 3\\.\\.4, 0 with an RTK fix" "" info ${ULOG})
expect_run(info_ulog_json 0 "\"topic\": \"sensor_gyro\",[ \n]*\"instance\": 1,[ \n]*\"samples\": 62" "" info --json ${ULOG})
expect_run(convert_ulog 0 "11986 IMU, 1201 telemetry and 0 ground-truth samples.*rates less the EKF's bias \\(62 samples, mean 0\\.292 -0\\.036 0\\.029 deg/s\\)" "" convert ${ULOG} ${WORK}/px4)
expect_run(convert_ulog_gyro_as_logged 0 "GPS samples with an RTK fix\\)\n$" "" convert ${ULOG} ${WORK}/px4f --gyro-bias-topic none)
foreach(name imu.csv telemetry.csv)
  if(NOT EXISTS ${WORK}/px4/${name})
    message(SEND_ERROR "convert LOG.ulg DIR wrote no ${name}")
  endif()
endforeach()
if(EXISTS ${WORK}/px4/rtk.csv)
  message(SEND_ERROR "convert LOG.ulg DIR wrote rtk.csv from a log without an RTK fix")
endif()
execute_process(COMMAND head -c 700001 ${ULOG} OUTPUT_FILE ${WORK}/cut.ulg)
expect_run(info_ulog_cut 0 "topics:" "warning: .*cut.ulg: log cut off: read to its last whole message; byte [0-9]+: the log ends" info ${WORK}/cut.ulg)
expect_run(convert_ulog_gps_as_truth 0 "62 ground-truth samples \\(truth: rtk; 62 of 62" "" convert ${ULOG} ${WORK}/px4b --truth rtk --min-rtk-fix 3)
expect_run(convert_ulog_bad_truth 2 "" "--truth must be auto, rtk, lidar or none" convert ${ULOG} ${WORK}/px4c --truth gps)
# Every topic of the mapping can be renamed; a mapping option without a log is refused, not ignored.
expect_run(convert_ulog_gps_topic 2 "" "none of the 0 'vehicle_gps_nope' samples has an RTK fix" convert ${ULOG} ${WORK}/px4d --truth rtk --min-rtk-fix 3 --gps-topic vehicle_gps_nope)
expect_run(convert_ulog_lidar_topic 2 "" "no downward 'range_nope' range" convert ${ULOG} ${WORK}/px4e --truth lidar --lidar-topic range_nope)
expect_run(convert_events_with_ulog_option 2 "" "--home-topic is for a PX4 log, and none is given" convert ${WORK}/good.csv ${WORK}/h.csv --home-topic home)

# AEDAT4: convert CSV -> AEDAT4 -> CSV keeps the events exactly; info reads the table.
expect_run(convert_to_aedat4 0 "" "" convert ${WORK}/good.csv ${WORK}/good.aedat4 --width 16 --height 8)
expect_run(info_aedat4 0 "stream 0: +events \\(EVTS\\) 16x8, 1 packets, 3 elements" "" info ${WORK}/good.aedat4)
expect_run(convert_back 0 "" "" convert ${WORK}/good.aedat4 ${WORK}/back.csv)
file(READ ${WORK}/back.csv back)
if(NOT back STREQUAL "t,x,y,p\n1000000,3,4,1\n1500000,9,2,0\n3000000,0,7,1\n")
  message(SEND_ERROR "AEDAT4 round trip changed the events:\n${back}")
endif()
expect_run(convert_zstd 0 "" "" convert ${WORK}/good.csv ${WORK}/good_zstd.aedat4 --compression zstd)
expect_run(info_zstd_json 0 "\"compression\": \"zstd\".*\"width\": 10,[ \n]*\"height\": 8" "" info --json ${WORK}/good_zstd.aedat4)
expect_run(convert_bad_compression 2 "" "unknown AEDAT4 compression 'gzip'" convert ${WORK}/good.csv ${WORK}/x.aedat4 --compression gzip)
# TXT output is the TXT layout; a size must be whole and positive; an unknown extension is refused.
expect_run(convert_to_txt 0 "" "" convert ${WORK}/good.aedat4 ${WORK}/good_out.txt)
file(READ ${WORK}/good_out.txt txt)
if(NOT txt STREQUAL "1.000000 3 4 1\n1.500000 9 2 0\n3.000000 0 7 1\n")
  message(SEND_ERROR "convert to .txt wrote:\n${txt}")
endif()
expect_run(convert_negative_width 2 "" "--width must be in \\[1, 65535\\], got -5" convert ${WORK}/good.csv ${WORK}/w.aedat4 --width -5 --height 8)
expect_run(convert_half_size 2 "" "give both --width and --height" convert ${WORK}/good.csv ${WORK}/w.aedat4 --width 16)
# Outputs that are not regular files: a FIFO is written in place (a reader gets the events), a
# link is followed (the link stays, the file it names is written).
file(REMOVE ${WORK}/fifo.csv ${WORK}/fifo_captured.csv)
execute_process(COMMAND mkfifo ${WORK}/fifo.csv)
string(REPLACE "|" " " runner_words "${RUNNER}")
execute_process(COMMAND sh -c "cat ${WORK}/fifo.csv > ${WORK}/fifo_captured.csv & ${runner_words} ${EVALT} convert ${WORK}/good.csv ${WORK}/fifo.csv; rc=$?; wait; exit $rc"
                RESULT_VARIABLE rc)
file(READ ${WORK}/fifo_captured.csv captured)
if(NOT rc EQUAL 0 OR NOT captured STREQUAL "t,x,y,p\n1000000,3,4,1\n1500000,9,2,0\n3000000,0,7,1\n")
  message(SEND_ERROR "convert into a FIFO: rc=${rc}, the reader got:\n${captured}")
endif()
execute_process(COMMAND test -p ${WORK}/fifo.csv RESULT_VARIABLE still_fifo)
if(NOT still_fifo EQUAL 0)
  message(SEND_ERROR "convert replaced the FIFO with a file")
endif()
file(WRITE ${WORK}/real.csv "old")
file(CREATE_LINK real.csv ${WORK}/link.csv SYMBOLIC)
expect_run(convert_into_link 0 "" "" convert ${WORK}/good.csv ${WORK}/link.csv)
file(READ ${WORK}/real.csv linked)
if(NOT IS_SYMLINK ${WORK}/link.csv OR NOT linked MATCHES "^t,x,y,p\n1000000")
  message(SEND_ERROR "convert into a link: the link was replaced or its file not written")
endif()
expect_run(convert_unknown_extension 2 "" "name it .aedat4, .csv or .txt" convert ${WORK}/good.csv ${WORK}/out.evt)

# A damaged AEDAT4 file: one line naming the byte offset, exit 2, and no partial output.
file(WRITE ${WORK}/bad.aedat4 "#!AER-DAT4.0\r\nZZZZ this is not a flatbuffer at all")
expect_run(info_damaged_aedat4 2 "" "bad.aedat4: byte 14: " info ${WORK}/bad.aedat4)
expect_run(convert_damaged_aedat4 2 "" "bad.aedat4: byte 14: " convert ${WORK}/bad.aedat4 ${WORK}/from_bad.csv)
file(WRITE ${WORK}/text.aedat4 "t,x,y,p\n1000000,3,4,1\n1500000,9,2,0\n")
expect_run(info_not_aedat4 2 "" "text.aedat4: byte 0: not an AEDAT 4.0 file" info ${WORK}/text.aedat4)
# A recording cut short (`head -c`): exit 2 naming where it ends, unless --salvage, which reads
# the whole packets and says how much in one warning line.
execute_process(COMMAND head -c 1190063 ${DATA}/davis346-aestream/davis.aedat4 OUTPUT_FILE ${WORK}/cut.aedat4)
expect_run(info_cut_aedat4 2 "" "cut.aedat4: byte 1190063: truncated file" info ${WORK}/cut.aedat4)
expect_run(info_salvage 0 "events: +117667 .*salvaged: +salvaged 117667 events from 13 whole event packets" ""
           info --salvage ${WORK}/cut.aedat4)
expect_run(convert_cut_aedat4 2 "" "cut.aedat4: byte 1190063: truncated file" convert ${WORK}/cut.aedat4 ${WORK}/cut.csv)
if(EXISTS ${WORK}/cut.csv)
  message(SEND_ERROR "a failed convert left cut.csv behind")
endif()
expect_run(convert_salvage 0 "" "^evalt: warning: [^\n]*cut.aedat4: salvaged 117667 events[^\n]*\n$"
           convert --salvage ${WORK}/cut.aedat4 ${WORK}/cut.csv)
# --io-threads: the same output, warnings and errors whatever the count.
expect_run(info_salvage_io_threads 0 "events: +117667 .*salvaged: +salvaged 117667 events from 13 whole event packets" ""
           info --salvage --io-threads 3 ${WORK}/cut.aedat4)
expect_run(info_bad_line_io_threads 2 "" "bad.csv:3: bad x" info --io-threads 2 ${WORK}/bad.csv)
expect_run(convert_salvage_io_threads 0 "" "^evalt: warning: [^\n]*cut.aedat4: salvaged 117667 events[^\n]*\n$"
           convert --salvage --io-threads 3 ${WORK}/cut.aedat4 ${WORK}/cut3.csv)
file(READ ${WORK}/cut.csv one_thread)
file(READ ${WORK}/cut3.csv three_threads)
if(NOT one_thread STREQUAL three_threads)
  message(SEND_ERROR "convert --io-threads 3 wrote other events than one thread")
endif()
expect_run(io_threads_range 2 "" "--io-threads must be in \\[1, 64\\], got 0" convert --io-threads 0 ${WORK}/good.csv ${WORK}/x.aedat4)
# Load shedding's cap and the simulator's threads: refused before any work, nothing written.
expect_run(run_shedding_bad 2 "" "--max-events-per-slice must be a count of events .* got 'banana'"
           run --flight ${DATA}/flight-tiny --max-events-per-slice banana --out ${WORK}/shed.csv)
expect_run(bench_shedding_bad 2 "" "^evalt: --max-events-per-slice must be a count of events .* got '-5'\n$"
           bench --max-events-per-slice -5)
expect_run(simulate_threads_bad 2 "" "--threads must be in \\[0, 1024\\], got -3" simulate --out ${WORK}/sim --threads -3)
# A bench config with a bad key: its file, line and key, before anything is simulated.
file(WRITE ${WORK}/bench_bad.yaml "%YAML:1.0\naltitude:\n  direction_max_roll_deg: 200\n")
expect_run(bench_config_bad 2 "" "^evalt: .*bench_bad.yaml:3:27: key 'altitude.direction_max_roll_deg' must be 0..180, got 200\n$"
           bench --config ${WORK}/bench_bad.yaml --json ${WORK}/bench.json)
expect_run(bench_config_missing 2 "" "no_such.yaml" bench --config ${WORK}/no_such.yaml --json ${WORK}/bench.json)
foreach(left shed.csv sim bench.json)
  if(EXISTS ${WORK}/${left})
    message(SEND_ERROR "a refused command left ${left} behind")
  endif()
endforeach()
file(MAKE_DIRECTORY ${WORK}/cut_flight)
foreach(f camera.yaml imu.csv rtk.csv telemetry.csv)
  file(COPY ${DATA}/flight-tiny/${f} DESTINATION ${WORK}/cut_flight)
endforeach()
execute_process(COMMAND head -c 461273 ${DATA}/flight-tiny/events.aedat4 OUTPUT_FILE ${WORK}/cut_flight/events.aedat4)
expect_run(run_cut_aedat4 2 "" "events.aedat4: byte 461273: truncated file" run --flight ${WORK}/cut_flight)
# MAVLink: the options need --tlog, and are checked before the run.
expect_run(run_mavlink_without_tlog 2 "" "--mavlink-sysid needs --tlog" run --flight ${DATA}/flight-tiny --mavlink-sysid 5)
expect_run(run_mavlink_bad_messages 2 "" "--mavlink-messages takes distance-sensor, odometry or both, not 'range'"
           run --flight ${DATA}/flight-tiny --tlog ${WORK}/x.tlog --mavlink-messages range)
expect_run(run_mavlink_bad_sysid 2 "" "--mavlink-sysid" run --flight ${DATA}/flight-tiny --tlog ${WORK}/x.tlog --mavlink-sysid 0)
expect_run(run_tlog_bad_path 2 "" "no_such_dir/x.tlog" run --flight ${DATA}/flight-tiny --tlog ${WORK}/no_such_dir/x.tlog)
if(EXISTS ${WORK}/x.tlog)
  message(SEND_ERROR "a refused run left ${WORK}/x.tlog behind")
endif()
# A .tlog is described as MAVLink (it was read as CSV events): frames by message, the time span.
expect_run(run_tlog 0 "mavlink    [0-9]+ frames to [^\n]*sent.tlog: [1-9][0-9]* DISTANCE_SENSOR, 0 ODOMETRY, [1-9][0-9]* HEARTBEAT"
           "" run --flight ${DATA}/flight-tiny --tlog ${WORK}/sent.tlog)
expect_run(info_tlog 0 "format: +tlog.*records: +[0-9]+ \\(0 bad checksums.*message: +HEARTBEAT \\(0\\): [0-9]+\n.*DISTANCE_SENSOR \\(132\\)"
           "" info ${WORK}/sent.tlog)
expect_run(info_tlog_json 0 "\"format\": \"tlog\".*\"name\": \"DISTANCE_SENSOR\"" "" info --json ${WORK}/sent.tlog)
expect_run(live_no_autopilot 2 "" "udp:127.0.0.1:24599: no autopilot answered TIMESYNC within 0.3 s"
           live --flight ${DATA}/flight-tiny --mavlink udp:127.0.0.1:24599 --sync-timeout-s 0.3 --out ${WORK}/live.csv)
expect_run(live_bad_address 2 "" "mavlink address 'tcp:1.2.3.4:5': give udp:HOST:PORT or udpin:PORT"
           live --flight ${DATA}/flight-tiny --mavlink tcp:1.2.3.4:5)
if(EXISTS ${WORK}/live.csv)
  message(SEND_ERROR "a failed live run left ${WORK}/live.csv behind")
endif()
expect_run(run_salvage 0 "MRE" "warning: [^\n]*events.aedat4: salvaged [0-9]+ events from [0-9]+ whole event packets; [^\n]* 1 damaged packet skipped\n$"
           run --salvage --flight ${WORK}/cut_flight)
expect_run(run_salvage_io_threads 0 "MRE" "warning: [^\n]*events.aedat4: salvaged [0-9]+ events from [0-9]+ whole event packets; [^\n]* 1 damaged packet skipped\n$"
           run --salvage --io-threads 2 --flight ${WORK}/cut_flight)

# A CSV whose last line is bad: convert stops with exit 2 and leaves no output behind.
file(WRITE ${WORK}/late_bad.csv "t,x,y,p\n1,1,1,1\n2,2,2,0\n3,x,3,1\n")
expect_run(convert_late_error 2 "" "late_bad.csv:4: bad x" convert ${WORK}/late_bad.csv ${WORK}/late.aedat4 --width 8 --height 8)
foreach(out from_bad.csv late.aedat4)
  if(EXISTS ${WORK}/${out})
    message(SEND_ERROR "a failed convert left ${out} behind")
  endif()
endforeach()
file(GLOB leftovers ${WORK}/*.partial-*)
if(leftovers)
  message(SEND_ERROR "temporary files left behind: ${leftovers}")
endif()
