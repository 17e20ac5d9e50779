# Golden traces: the pipeline must reproduce data/golden/*.csv exactly, timing columns
# (process_ms, slack_ms) aside, on the bundled tiny flight and on a simulated 10 s mission
# (the simulator's events included), at each thread count. Any change to the estimates shows
# up here; an intended one is recorded by running this script with -DUPDATE=ON and saying in
# the commit why the figures moved.
#   -DEVALT=<binary> -DRUNNER=<emulator|...> -DWORK=<scratch> -DDATA=<repo>/data -DCASE=tiny|mission
string(REPLACE "|" ";" RUNNER_LIST "${RUNNER}")
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(run_evalt)
  execute_process(COMMAND ${RUNNER_LIST} ${EVALT} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "evalt ${ARGN}: rc=${rc}\n${out}\n${err}")
  endif()
endfunction()

# The trace without its two timing columns (the 8th and 9th), as one string.
function(estimates_of trace out_var)
  file(STRINGS ${trace} lines)
  set(text "")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^([^,]*,[^,]*,[^,]*,[^,]*,[^,]*,[^,]*,[^,]*),[^,]*,[^,]*" "\\1" line "${line}")
    string(APPEND text "${line}\n")
  endforeach()
  set(${out_var} "${text}" PARENT_SCOPE)
endfunction()

function(check flight name threads)
  run_evalt(run --flight ${flight} --threads ${threads} --out ${WORK}/${name}.csv)
  estimates_of(${WORK}/${name}.csv actual)
  set(golden ${DATA}/golden/${name}.csv)
  if(UPDATE)
    file(WRITE ${golden} "${actual}")
    return()
  endif()
  file(READ ${golden} expected)
  if(NOT actual STREQUAL expected)
    file(WRITE ${WORK}/${name}.actual.csv "${actual}")
    message(SEND_ERROR "${name}: the trace differs from ${golden} (see ${WORK}/${name}.actual.csv)")
  endif()
endfunction()

if(CASE STREQUAL "tiny")
  foreach(threads 1 2 3)
    check(${DATA}/flight-tiny tiny_threads${threads} ${threads})
  endforeach()
elseif(CASE STREQUAL "mission")
  run_evalt(simulate --out ${WORK}/mission --scenario mission --duration 10 --width 320 --height 240)
  foreach(threads 1 2 3)
    check(${WORK}/mission mission10s_320x240_threads${threads} ${threads})
  endforeach()
else()
  message(FATAL_ERROR "CASE must be tiny or mission")
endif()
