find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per area keeps link time low on small CI machines.
function(evalt_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE evalt::evalt GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    EVALT_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
  evalt_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

evalt_add_test(core_test core/event_test.cpp core/atomic_file_test.cpp core/function_ref_test.cpp
               core/enum_names_test.cpp core/event_source_test.cpp core/samples_test.cpp
               core/error_test.cpp core/host_port_test.cpp)
evalt_add_test(io_test io/events/csv_event_reader_test.cpp io/events/csv_event_writer_test.cpp io/flights/sample_csv_test.cpp
               io/events/event_file_info_test.cpp io/events/aedat4_test.cpp io/calibration/camera_yaml_test.cpp io/text/yaml_reader_test.cpp
               io/flights/flight_folder_test.cpp io/logs/ulog_test.cpp io/logs/clock_alignment_test.cpp
               io/logs/ulog_flight_test.cpp io/events/aedat4_stream_test.cpp io/logs/ulog_info_test.cpp
               io/events/aedat4_compression_test.cpp)
# The readers' decoding threads: the same events and errors at 1, 2 and 3 io threads.
evalt_add_test(io_parallel_test io/ordered_work_queue_test.cpp io/events/parallel_decoding_test.cpp)
target_include_directories(io_parallel_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
# The AEDAT4 tests build damaged headers with the generated schema, and test its codec alone.
target_include_directories(io_test PRIVATE ${PROJECT_BINARY_DIR}/generated ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(io_test PRIVATE PkgConfig::ZSTD)
add_dependencies(io_test evalt)
# The ROS 2 bag containers: MCAP (hand-built files, and @mcap/core's from tests/io/bags/node when
# node and `npm ci` there are at hand) and rosbag2 SQLite (bags written by Python's sqlite3).
find_program(EVALT_BAGS_NODE NAMES node nodejs)
find_package(Python3 COMPONENTS Interpreter)
evalt_add_test(io_ros2_bags_test io/bags/mcap_test.cpp io/bags/mcap_node_test.cpp io/bags/ros2_sqlite_test.cpp)
target_link_libraries(io_ros2_bags_test PRIVATE PkgConfig::LZ4 PkgConfig::ZSTD)
target_compile_definitions(io_ros2_bags_test PRIVATE
  EVALT_NODE="$<$<BOOL:${EVALT_BAGS_NODE}>:${EVALT_BAGS_NODE}>"
  EVALT_MCAP_NODE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/io/bags/node"
  EVALT_PYTHON="$<$<BOOL:${Python3_EXECUTABLE}>:${Python3_EXECUTABLE}>"
  EVALT_DB3_WRITER="${CMAKE_CURRENT_SOURCE_DIR}/io/bags/write_db3_bag.py")
# Acceptance of the recording readers: a simulated flight as ROS 2 CDR in MCAP (@mcap/core,
# node) and in .db3 bags (Python's sqlite3), each with its own CDR encoder; EVT3 and mono
# EventPackets; every format through convert_event_file to AEDAT4 and back.
evalt_add_test(io_recordings_test io/recordings/ros2_flight_test.cpp io/recordings/event_packet_test.cpp
               io/recordings/recording_roundtrip_test.cpp)
target_link_libraries(io_recordings_test PRIVATE PkgConfig::LZ4 PkgConfig::ZSTD BZip2::BZip2)
target_compile_definitions(io_recordings_test PRIVATE
  EVALT_NODE="$<$<BOOL:${EVALT_BAGS_NODE}>:${EVALT_BAGS_NODE}>"
  EVALT_MCAP_NODE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/io/bags/node"
  EVALT_PYTHON="$<$<BOOL:${Python3_EXECUTABLE}>:${Python3_EXECUTABLE}>"
  EVALT_DB3_FLIGHT_WRITER="${CMAKE_CURRENT_SOURCE_DIR}/io/bags/write_db3_flight.py")
# The same recordings as files, for the CLI tests (tests/cli/recordings_cli_test.cmake).
add_executable(recording_fixture_writer io/recordings/recording_fixture_writer.cpp)
target_link_libraries(recording_fixture_writer PRIVATE evalt::evalt PkgConfig::LZ4 PkgConfig::ZSTD BZip2::BZip2)
target_include_directories(recording_fixture_writer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
evalt_set_warnings(recording_fixture_writer)
# The public datasets' text files (UZH-FPV, the Event Camera Dataset), read as flights.
evalt_add_test(io_datasets_test io/datasets/dataset_text_test.cpp io/datasets/dataset_test.cpp)
# A simulated flight written in the UZH-FPV text layout, read back.
evalt_add_test(io_datasets_writer_test io/datasets/uzh_fpv_writer_test.cpp)
evalt_add_test(io_jaer_aedat_test io/events/jaer_aedat_test.cpp io/events/jaer_aedat31_test.cpp)
evalt_add_test(io_prophesee_test io/events/evt3_decoder_test.cpp io/events/prophesee_raw_test.cpp
               io/events/prophesee_dat_test.cpp)
# ROS 1 bags and the ROS message decoders; the test writer compresses chunks itself.
evalt_add_test(io_bags_test io/bags/ros1_bag_test.cpp io/bags/ros_messages_test.cpp io/bags/bag_reader_test.cpp)
target_link_libraries(io_bags_test PRIVATE PkgConfig::LZ4 BZip2::BZip2)
evalt_add_test(slicing_test slicing/slicer_test.cpp slicing/pi_adaptive_slicer_test.cpp)
evalt_add_test(accumulation_test accumulation/edge_accumulator_test.cpp accumulation/event_sampler_test.cpp
               accumulation/event_time_image_test.cpp
               accumulation/shed_controller_test.cpp)
evalt_add_test(features_test features/gradient_scored_fast_test.cpp)
evalt_add_test(flow_test flow/pyr_lk_test.cpp flow/flow_filter_test.cpp flow/sparse_flow_test.cpp)
evalt_add_test(geometry_test geometry/frames_test.cpp geometry/camera_model_test.cpp geometry/gyro_integrator_test.cpp
               geometry/derotation_test.cpp geometry/pose_telemetry_test.cpp geometry/gyro_bias_estimator_test.cpp)
evalt_add_test(altitude_test altitude/altitude_estimator_test.cpp altitude/camera_orientation_test.cpp altitude/altitude_filter_test.cpp
               altitude/focus_of_expansion_test.cpp altitude/ground_plane_motion_test.cpp
               altitude/skidding_turn_test.cpp
               altitude/travel_direction_calibration_test.cpp)
evalt_add_test(sim_test sim/event_camera_test.cpp sim/trajectory_test.cpp sim/flight_simulator_test.cpp
               sim/scene_test.cpp sim/simulator_threads_test.cpp)
# The same tests through OpenCV's plain C++ universal intrinsics, as a CPU with neither SSE2 nor
# NEON runs the renderer's and the event camera's vector code: their sources (the renderer's
# three, its kernel's intrinsics among them) compiled that way into the test itself, whose
# definitions the linker takes before the library's.
evalt_add_test(sim_scalar_simd_test sim/event_camera_test.cpp sim/flight_simulator_test.cpp sim/scene_test.cpp
               ${PROJECT_SOURCE_DIR}/src/sim/ground_texture.cpp ${PROJECT_SOURCE_DIR}/src/sim/render_kernel.cpp
               ${PROJECT_SOURCE_DIR}/src/sim/scene_renderer.cpp ${PROJECT_SOURCE_DIR}/src/sim/event_camera.cpp)
target_compile_definitions(sim_scalar_simd_test PRIVATE CV_FORCE_SIMD128_CPP)
target_include_directories(sim_scalar_simd_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
evalt_add_test(pipeline_test pipeline/sensor_sync_test.cpp pipeline/slice_estimator_test.cpp pipeline/threaded_job_runner_test.cpp
               pipeline/pipeline_config_test.cpp pipeline/pipeline_test.cpp pipeline/travel_direction_test.cpp
               pipeline/sigma_budget_test.cpp pipeline/gyro_bias_learning_test.cpp
               pipeline/load_shedding_test.cpp pipeline/shared_accumulation_test.cpp)
target_include_directories(pipeline_test PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the scheduler's private types
evalt_add_test(evaluation_test evaluation/memory_bandwidth_test.cpp evaluation/trace_test.cpp evaluation/metrics_test.cpp evaluation/report_test.cpp
               evaluation/flight_run_test.cpp evaluation/throughput_test.cpp evaluation/plot_test.cpp
               evaluation/dataset_flight_test.cpp)
evalt_add_test(study_test study/study_test.cpp)
evalt_add_test(mavlink_test mavlink/mavlink_test.cpp mavlink/autopilot_side_test.cpp)
# The report and bench tests parse the JSON with an independent reader.
target_link_libraries(evaluation_test PRIVATE nlohmann_json::nlohmann_json)
# The analytic geometry tests project with OpenCV's own calib3d, independently of evalt.
target_link_libraries(geometry_test PRIVATE opencv_calib3d)
target_link_libraries(altitude_test PRIVATE opencv_calib3d)

string(REPLACE ";" "|" EVALT_RUNNER "${CMAKE_CROSSCOMPILING_EMULATOR}")
if(EVALT_BUILD_APPS)
  add_subdirectory(cli)
endif()

# The installed package works for a consumer: install into a scratch prefix, then configure
# and build a ten-line project that uses find_package(evalt).
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DEVALT_BINARY_DIR=${CMAKE_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -DGENERATOR=${CMAKE_GENERATOR}
    -DFIXTURE=${CMAKE_SOURCE_DIR}/data/flight-tiny
    -DTOOLCHAIN=${CMAKE_TOOLCHAIN_FILE}
    "-DRUNNER=${EVALT_RUNNER}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer_find_package PROPERTIES LABELS "install" TIMEOUT 300)

# `evalt simulate --scenario quad` into a flight folder and a UZH-FPV sequence.
if(EVALT_BUILD_APPS)
  add_test(NAME sim_simulate_quad
    COMMAND ${CMAKE_COMMAND} -DEVALT=$<TARGET_FILE:evalt_cli> "-DRUNNER=${EVALT_RUNNER}"
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/simulate_quad -P ${CMAKE_CURRENT_SOURCE_DIR}/sim/simulate_quad_cli_test.cmake)
endif()

# Golden traces: the estimates of the bundled flight and of a simulated 10 s mission must stay
# exactly as recorded in data/golden (see tests/golden/golden_test.cmake to record a change).
if(EVALT_BUILD_APPS)
  foreach(case tiny mission)
    add_test(NAME golden_${case}
      COMMAND ${CMAKE_COMMAND} -DEVALT=$<TARGET_FILE:evalt_cli> "-DRUNNER=${EVALT_RUNNER}"
              -DWORK=${CMAKE_CURRENT_BINARY_DIR}/golden_${case} -DDATA=${PROJECT_SOURCE_DIR}/data -DCASE=${case}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden_test.cmake)
    set_tests_properties(golden_${case} PROPERTIES LABELS "golden" TIMEOUT 600)
  endforeach()
endif()

add_subdirectory(fuzz)

# MAVLink against an independent implementation, node-mavlink (pinned in tests/mavlink/node,
# installed there by `npm ci`, as the bootstrap's test mode does): skipped, visibly, without
# node or without that install.
add_executable(mavlink_interop_check mavlink/interop_check.cpp)
target_link_libraries(mavlink_interop_check PRIVATE evalt::evalt nlohmann_json::nlohmann_json)
evalt_set_warnings(mavlink_interop_check)
# A camera on the network for `evalt live`: an event file served as DV's network output.
add_executable(dv_stream_server io/events/dv_stream_server.cpp)
target_link_libraries(dv_stream_server PRIVATE evalt::evalt)
target_include_directories(dv_stream_server PRIVATE ${PROJECT_BINARY_DIR}/generated)
add_dependencies(dv_stream_server evalt)
evalt_set_warnings(dv_stream_server)
if(EVALT_BUILD_APPS)
  find_program(EVALT_NODE NAMES node nodejs)
  add_test(NAME mavlink_node_interop
    COMMAND ${CMAKE_COMMAND} -DEVALT=$<TARGET_FILE:evalt_cli> -DCHECK=$<TARGET_FILE:mavlink_interop_check>
            -DDV_SERVER=$<TARGET_FILE:dv_stream_server> "-DRUNNER=${EVALT_RUNNER}" -DNODE=${EVALT_NODE} -DNODE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/mavlink/node
            -DDATA=${PROJECT_SOURCE_DIR}/data -DWORK=${CMAKE_CURRENT_BINARY_DIR}/mavlink_node_interop
            -P ${CMAKE_CURRENT_SOURCE_DIR}/mavlink/node_interop_test.cmake)
  set_tests_properties(mavlink_node_interop PROPERTIES TIMEOUT 300 SKIP_REGULAR_EXPRESSION "SKIPPED:")
endif()

# The layering of the areas and the include rules (tests/architecture/layering_test.cmake).
add_test(NAME architecture_layering COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}
                                            -P ${CMAKE_CURRENT_SOURCE_DIR}/architecture/layering_test.cmake)

# The docs against the repository and the CLI (tests/docs/check_docs.py): links resolve, the
# README's and the help's command lines parse, every option is in docs/cli.md, the README is
# short. The second test damages a copy and passes only if the checker catches it.
if(EVALT_BUILD_APPS)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_FOUND)
    add_test(NAME docs_check COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.py
                                     --root ${PROJECT_SOURCE_DIR} --evalt $<TARGET_FILE:evalt_cli>)
    add_test(NAME docs_check_catches_breakage
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.py
                     --root ${PROJECT_SOURCE_DIR} --evalt $<TARGET_FILE:evalt_cli> --breakage)
    set_tests_properties(docs_check docs_check_catches_breakage PROPERTIES LABELS "docs" TIMEOUT 120)
  else()
    add_test(NAME docs_check COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: no python3 to check the docs")
    set_tests_properties(docs_check PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
  endif()
endif()

# ROS 1 bags as ROS's own writer makes them (Debian's python3-rosbag, which the bootstrap's test
# mode installs), in each chunk compression, indexed and cut before the index: every event, IMU
# sample and pose must read back exactly. Skipped, visibly, without python3-rosbag. Debian's
# ROS packages are for its own python3, which a python3 earlier on the PATH may not be.
add_executable(rosbag_acceptance_check io/bags/rosbag_acceptance_check.cpp)
target_link_libraries(rosbag_acceptance_check PRIVATE evalt::evalt)
evalt_set_warnings(rosbag_acceptance_check)
find_program(EVALT_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(EVALT_SYSTEM_PYTHON3 python3)
add_test(NAME ros1_bag_rosbag_acceptance
  COMMAND ${CMAKE_COMMAND} -DPYTHON=${EVALT_SYSTEM_PYTHON3} -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/io/bags/write_rosbag.py
          -DCHECK=$<TARGET_FILE:rosbag_acceptance_check> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/rosbag_acceptance
          "-DRUNNER=${EVALT_RUNNER}" -P ${CMAKE_CURRENT_SOURCE_DIR}/io/bags/rosbag_acceptance.cmake)
set_tests_properties(ros1_bag_rosbag_acceptance PROPERTIES TIMEOUT 120 SKIP_REGULAR_EXPRESSION "SKIPPED:")
# The same flight from its folder and from a bag of its events and IMU: the same estimates.
if(EVALT_BUILD_APPS)
  add_test(NAME ros1_bag_flight_run
    COMMAND ${CMAKE_COMMAND} -DEVALT=$<TARGET_FILE:evalt_cli> -DPYTHON=${EVALT_SYSTEM_PYTHON3}
            -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/io/bags/flight_to_rosbag.py -DWORK=${CMAKE_CURRENT_BINARY_DIR}/rosbag_flight
            "-DRUNNER=${EVALT_RUNNER}" -P ${CMAKE_CURRENT_SOURCE_DIR}/io/bags/rosbag_flight_run.cmake)
  set_tests_properties(ros1_bag_flight_run PROPERTIES TIMEOUT 300 SKIP_REGULAR_EXPRESSION "SKIPPED:")
endif()

# The MVSEC (HDF5) layout: a sequence written by Debian's h5py (python3-h5py, for /usr/bin/python3,
# which the bootstrap's test mode installs; skipped, visibly, without it) reads back exactly;
# damaged files, written through libhdf5's C API by the test, are InputErrors. A build without
# HDF5 checks its stub instead.
evalt_add_test(io_hdf5_test io/datasets/mvsec_hdf5_test.cpp)
if(EVALT_WITH_HDF5)
  target_link_libraries(io_hdf5_test PRIVATE PkgConfig::HDF5)
endif()
target_compile_definitions(io_hdf5_test PRIVATE EVALT_TEST_HDF5=$<BOOL:${EVALT_WITH_HDF5}>
  EVALT_SYSTEM_PYTHON="$<$<BOOL:${EVALT_SYSTEM_PYTHON3}>:${EVALT_SYSTEM_PYTHON3}>"
  EVALT_MVSEC_WRITER="${CMAKE_CURRENT_SOURCE_DIR}/io/datasets/write_mvsec_hdf5.py")
