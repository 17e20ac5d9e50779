find_package(benchmark REQUIRED)

function(evalt_add_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE evalt::evalt benchmark::benchmark benchmark::benchmark_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  evalt_set_warnings(${name})
endfunction()

evalt_add_bench(edge_accumulator_bench accumulation/edge_accumulator_bench.cpp)
evalt_add_bench(csv_event_reader_bench io/csv_event_reader_bench.cpp)
evalt_add_bench(slicer_bench slicing/slicer_bench.cpp)
evalt_add_bench(gradient_scored_fast_bench features/gradient_scored_fast_bench.cpp)
evalt_add_bench(flow_bench flow/flow_bench.cpp)
