# ROS 1 bags written by ROS's own Python writer (python3-rosbag), read back by evalt:
#   cmake -DPYTHON=... -DSCRIPT=write_rosbag.py -DCHECK=rosbag_acceptance_check -DWORK=dir [-DRUNNER=...]
#         -P rosbag_acceptance.cmake
# Reports itself skipped ("SKIPPED:") when python3 or python3-rosbag is missing.
if(NOT PYTHON)
  message("SKIPPED: no python3 to write ROS bags with python3-rosbag")
  return()
endif()
file(REMOVE_RECURSE ${WORK})
execute_process(COMMAND ${PYTHON} ${SCRIPT} ${WORK} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 77)
  message("${out}")
  return()
elseif(NOT rc EQUAL 0)
  message(FATAL_ERROR "write_rosbag.py failed (${rc}):\n${out}${err}")
endif()
message("${out}")
string(REPLACE "|" ";" runner "${RUNNER}")
execute_process(COMMAND ${runner} ${CHECK} ${WORK} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "evalt does not read back what rosbag wrote")
endif()
