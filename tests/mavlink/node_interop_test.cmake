# MAVLink frames across two implementations: node-mavlink's frames decode in evalt to the
# fields it encoded, and every frame of `evalt run --tlog` on the bundled flight decodes in
# node-mavlink with a good checksum to the fields evalt has, carrying the trace's altitudes.
# Run with -DEVALT= -DCHECK= -DDV_SERVER= -DNODE= -DNODE_DIR= -DDATA= -DWORK= [-DRUNNER=].
if(NOT NODE)
  message("SKIPPED: no node or nodejs on this machine (bash cmake/bootstrap.sh test installs it)")
  return()
endif()
if(NOT EXISTS ${NODE_DIR}/node_modules/node-mavlink/package.json)
  message("SKIPPED: node-mavlink is not installed: run `npm ci` in ${NODE_DIR}")
  return()
endif()
string(REPLACE "|" ";" runner "${RUNNER}")
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${what}: ${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc})")
  endif()
endfunction()

run_step("node-mavlink encodes" ${NODE} ${NODE_DIR}/encode_frames.js ${WORK}/frames.bin)
run_step("evalt decodes them" ${runner} ${CHECK} frames ${WORK}/frames.bin ${WORK}/frames.json)
run_step("evalt encodes every message" ${runner} ${CHECK} write-all ${WORK}/all.tlog)
execute_process(COMMAND ${NODE} ${NODE_DIR}/decode_tlog.js ${WORK}/all.tlog OUTPUT_FILE ${WORK}/all.jsonl
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "node-mavlink could not read the .tlog (${rc}): ${err}")
endif()
run_step("node-mavlink decodes them" ${runner} ${CHECK} all ${WORK}/all.tlog ${WORK}/all.jsonl)
run_step("evalt run --tlog" ${runner} ${EVALT} run --flight ${DATA}/flight-tiny --out ${WORK}/trace.csv
         --tlog ${WORK}/run.tlog --mavlink-messages both)
execute_process(COMMAND ${NODE} ${NODE_DIR}/decode_tlog.js ${WORK}/run.tlog OUTPUT_FILE ${WORK}/decoded.jsonl
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "node-mavlink could not read the .tlog (${rc}): ${err}")
endif()
run_step("node-mavlink decodes it" ${runner} ${CHECK} tlog ${WORK}/run.tlog ${WORK}/decoded.jsonl ${WORK}/trace.csv
         ${DATA}/flight-tiny/telemetry.csv)

# evalt live against an autopilot played by node-mavlink over UDP on this machine (on a free
# port; it runs evalt and ends with it): the flight's IMU and telemetry at their rates, TIMESYNC
# answered; the estimates must reach it and match an offline run of the same flight.
# live_against_node(NAME OFFLINE TRACE [SERVER COMMAND...] [OPTIONS LIVE OPTIONS...]): COMMAND
# (given `--` and the autopilot's command line to run) serves the events; TRACE is the offline
# run to match.
function(live_against_node name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "OFFLINE" "SERVER;OPTIONS")
  set(before)
  if(arg_SERVER)
    set(before ${arg_SERVER} --)
  endif()
  execute_process(COMMAND ${before} ${NODE} ${NODE_DIR}/autopilot.js --imu ${DATA}/flight-tiny/imu.csv
                          --telemetry ${DATA}/flight-tiny/telemetry.csv --out ${WORK}/received_${name}.jsonl
                          --deadline-s 120 -- ${runner} ${EVALT} live --flight ${DATA}/flight-tiny ${arg_OPTIONS}
                          --mavlink "udp:127.0.0.1:{port}" --announce-replay-clock --out ${WORK}/live_${name}.csv
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 180)
  message("evalt live (${name}): ${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the live run (${name}) failed (${rc})")
  endif()
  run_step("live (${name}) against offline" ${runner} ${CHECK} live ${WORK}/live_${name}.csv ${arg_OFFLINE}
           ${WORK}/received_${name}.jsonl)
endfunction()
# Fixed windows: the adaptive window follows the flow, which the telemetry a slice held moves
# a little, so that on a loaded machine the slices could part from the offline run's.
file(WRITE ${WORK}/fixed.yaml "adaptive_slicing:\n  enabled: 0\nslicer:\n  window_ms: 20\n")
run_step("evalt run, fixed windows" ${runner} ${EVALT} run --flight ${DATA}/flight-tiny --config ${WORK}/fixed.yaml
         --out ${WORK}/trace_fixed.csv)
live_against_node(replayed OFFLINE ${WORK}/trace_fixed.csv OPTIONS --config ${WORK}/fixed.yaml)
# The same with the events from a camera on the network: the flight's events served as DV's
# network output does (packets of 1 ms, each when due), read by `evalt live` as they come.
live_against_node(network OFFLINE ${WORK}/trace_fixed.csv SERVER ${runner} ${DV_SERVER} ${DATA}/flight-tiny/events.aedat4
                  OPTIONS --events {events} --config ${WORK}/fixed.yaml)
