cmake_minimum_required(VERSION 3.22)
project(evalt VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Altitude above ground from an event camera's optical flow")

# Tests, benchmarks and the CLI are built by default only when evalt is the top-level
# project, so that add_subdirectory(evalt) in a flight stack builds just the library.
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(EVALT_TOP_LEVEL ON)
else()
  set(EVALT_TOP_LEVEL OFF)
endif()
option(EVALT_BUILD_TESTS "Build the GoogleTest suite" ${EVALT_TOP_LEVEL})
option(EVALT_BUILD_BENCH "Build the Google Benchmark programs" ${EVALT_TOP_LEVEL})
option(EVALT_BUILD_APPS "Build the evalt command line" ${EVALT_TOP_LEVEL})
option(EVALT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(EVALT_WARNINGS_AS_ERRORS "Treat compiler warnings as errors on evalt's own targets" OFF)
option(EVALT_FUZZ "Build the readers' libFuzzer targets, everything under ASan and UBSan (clang)" OFF)
# The Python module (python/): by default when top-level and pybind11 and Python's headers are
# found. Debian's own interpreter, where there is one, since Debian's numpy is built for it.
if(EVALT_TOP_LEVEL AND NOT EVALT_FUZZ)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
endif()
if(pybind11_FOUND)
  set(evalt_python_default ON)
else()
  set(evalt_python_default OFF)
endif()
option(EVALT_BUILD_PYTHON "Build the Python module (pybind11)" ${evalt_python_default})
if(EVALT_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "EVALT_FUZZ needs clang (libFuzzer): configure with the fuzz preset")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(cmake/EvaltWarnings.cmake)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d video)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
# Header-only, used inside the library only (never in a public header), so consumers of the
# installed package do not need it.
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
# ROS 1 bags compress chunks with bzip2 (Debian's libbz2-dev).
find_package(BZip2 REQUIRED)
# MVSEC's HDF5 files, through libhdf5's C API (Debian's libhdf5-dev); without it a stub throws.
# Found by pkg-config (Debian's serial flavour first): FindHDF5's C component needs the C
# language enabled, here and in every consumer of the installed package.
pkg_search_module(HDF5 QUIET IMPORTED_TARGET hdf5-serial hdf5)
option(EVALT_WITH_HDF5 "Read the MVSEC (HDF5) layout with libhdf5 (default: ON when libhdf5-dev is found)" ${HDF5_FOUND})
if(EVALT_WITH_HDF5 AND NOT HDF5_FOUND)
  message(FATAL_ERROR "EVALT_WITH_HDF5 needs libhdf5-dev (pkg-config module hdf5-serial or hdf5)")
endif()
find_program(FLATC flatc REQUIRED)

# C++ for our AEDAT4 flatbuffer schema, generated at build time.
set(EVALT_FBS ${CMAKE_CURRENT_SOURCE_DIR}/src/io/events/aedat4/aedat4_schema.fbs)
set(EVALT_FBS_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${EVALT_FBS_DIR}/aedat4_schema_generated.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${EVALT_FBS_DIR}
  COMMAND ${FLATC} --cpp --scoped-enums -o ${EVALT_FBS_DIR} ${EVALT_FBS}
  DEPENDS ${EVALT_FBS}
  COMMENT "flatc: AEDAT4 schema")

# One version number, project()'s, for the library, the package and `evalt --version`.
configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/public/evalt/version.hpp @ONLY)

add_library(evalt
  src/core/error.cpp
  src/core/atomic_file.cpp
  src/core/samples.cpp
  src/core/host_port.cpp
  src/io/text/text_input.cpp
  src/io/text/headered_csv.cpp
  src/io/events/csv_event_reader.cpp
  src/io/events/csv_event_writer.cpp
  src/io/flights/sample_csv.cpp
  src/io/text/yaml_reader.cpp
  src/io/datasets/text_rows.cpp
  src/io/datasets/dataset_text.cpp
  src/io/datasets/dataset.cpp
  src/io/datasets/dataset_info.cpp
  src/io/calibration/camera_yaml.cpp
  src/io/events/event_file_info.cpp
  src/io/events/event_file.cpp
  src/io/events/event_file_format.cpp
  src/io/events/event_file_info_formats.cpp
  src/io/flights/flight_folder.cpp
  src/io/datasets/uzh_fpv_writer.cpp
  src/io/flights/recording_folder.cpp
  src/io/events/aedat4/aedat4.cpp
  src/io/events/aedat4/aedat4_writer.cpp
  src/io/ordered_work_queue.cpp
  src/io/logs/ulog.cpp
  src/io/logs/ulog_fields.cpp
  src/io/logs/ulog_flight.cpp
  src/io/logs/clock_alignment.cpp
  src/io/logs/ulog_writer.cpp
  src/io/events/aedat4/compression.cpp
  src/io/events/aedat4/stream_xml.cpp
  src/io/events/aedat4/packet_decoding.cpp
  src/io/events/aedat4/aedat4_stream.cpp
  src/io/bags/mcap.cpp
  src/io/bags/mcap_records.cpp
  src/io/bags/ros2_sqlite.cpp
  src/io/events/jaer/jaer_aedat.cpp
  src/io/events/jaer/jaer_header.cpp
  src/io/events/jaer/aedat2_decoding.cpp
  src/io/events/jaer/aedat31_decoding.cpp
  src/io/events/prophesee/evt3_decoder.cpp
  src/io/events/prophesee/evt2_decoder.cpp
  src/io/events/prophesee/percent_header.cpp
  src/io/events/prophesee/prophesee_raw.cpp
  src/io/events/prophesee/prophesee_dat.cpp
  src/io/bags/ros1_bag.cpp
  src/io/bags/ros1_records.cpp
  src/io/bags/chunk_decompression.cpp
  src/io/bags/ros_messages.cpp
  src/io/bags/ros_event_messages.cpp
  src/io/bags/bag_reader.cpp
  src/io/bags/evt3_packets.cpp
  ${EVALT_FBS_DIR}/aedat4_schema_generated.h
  src/slicing/slicer.cpp
  src/slicing/pi_adaptive_slicer.cpp
  src/accumulation/edge_accumulator.cpp
  src/accumulation/event_time_image.cpp
  src/accumulation/event_sampler.cpp
  src/accumulation/shed_controller.cpp
  src/features/gradient_scored_fast.cpp
  src/flow/pyr_lk.cpp
  src/flow/flow_filter.cpp
  src/flow/sparse_flow.cpp
  src/geometry/camera_model.cpp
  src/geometry/gyro_integrator.cpp
  src/geometry/gyro_bias_estimator.cpp
  src/geometry/derotation.cpp
  src/geometry/pose_telemetry.cpp
  src/altitude/altitude_estimator.cpp
  src/altitude/focus_of_expansion.cpp
  src/altitude/ground_plane_motion.cpp
  src/altitude/altitude_filter.cpp
  src/altitude/travel_direction_calibration.cpp
  src/sim/trajectory.cpp
  src/sim/quad_path.cpp
  src/sim/ground_texture.cpp
  src/sim/render_kernel.cpp
  src/sim/scene_renderer.cpp
  src/sim/event_camera.cpp
  src/sim/flight_simulator.cpp
  src/sim/keyframe_warp.cpp
  src/pipeline/worker_thread.cpp
  src/pipeline/shared_accumulation.cpp
  src/pipeline/threaded_job_runner.cpp
  src/pipeline/slice_result.cpp
  src/pipeline/sensor_sync.cpp
  src/pipeline/pipeline_config.cpp
  src/pipeline/slice_estimator.cpp
  src/pipeline/pipeline.cpp
  src/mavlink/frame.cpp
  src/mavlink/messages.cpp
  src/mavlink/tlog.cpp
  src/mavlink/tlog_info.cpp
  src/mavlink/altitude_output.cpp
  src/mavlink/autopilot_link.cpp
  src/mavlink/udp_link.cpp
  src/evaluation/trace.cpp
  src/evaluation/metrics.cpp
  src/evaluation/report.cpp
  src/evaluation/plot.cpp
  src/evaluation/flow_video.cpp
  src/evaluation/flight_run.cpp
  src/evaluation/throughput.cpp
  src/evaluation/memory_bandwidth.cpp
  src/evaluation/live_run.cpp
  src/study/study_spec.cpp
  src/study/study_grid.cpp
  src/study/study_runner.cpp
  src/study/study_outputs.cpp
  src/study/study_jobs.cpp
)
add_library(evalt::evalt ALIAS evalt)
target_compile_features(evalt PUBLIC cxx_std_20)
set_target_properties(evalt PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON
                                       VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(evalt PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/public>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(evalt PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${EVALT_FBS_DIR})
target_link_libraries(evalt PRIVATE PkgConfig::LZ4 PkgConfig::ZSTD PkgConfig::SQLITE3 BZip2::BZip2 yaml-cpp
                      $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
if(EVALT_WITH_HDF5)
  target_sources(evalt PRIVATE src/io/datasets/hdf5_file.cpp src/io/datasets/mvsec_hdf5.cpp)
  target_link_libraries(evalt PRIVATE PkgConfig::HDF5)
else()
  target_sources(evalt PRIVATE src/io/datasets/mvsec_hdf5_stub.cpp)
endif()
target_link_libraries(evalt PUBLIC opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d opencv_video Eigen3::Eigen Threads::Threads)
evalt_set_warnings(evalt)

if(EVALT_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(EVALT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(EVALT_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
if(EVALT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(EVALT_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# --- install: headers, library, and an export set found by find_package(evalt) ---
include(CMakePackageConfigHelpers)
install(TARGETS evalt EXPORT evaltTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/evalt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/public/evalt/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/evalt)
install(EXPORT evaltTargets NAMESPACE evalt::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/evalt)
configure_package_config_file(cmake/evaltConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/evaltConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/evalt)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/evaltConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/evaltConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/evaltConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/evalt)
