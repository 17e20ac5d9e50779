find_package(CLI11 REQUIRED)

add_executable(evalt_cli main.cpp command_support.cpp info_command.cpp convert_command.cpp convert_folders.cpp simulate_command.cpp
                         simulate_options.cpp run_command.cpp run_inputs.cpp dataset_options.cpp eval_command.cpp bench_command.cpp ulog_options.cpp
                         study_command.cpp live_command.cpp frames_command.cpp mavlink_options.cpp shedding_option.cpp)
set_target_properties(evalt_cli PROPERTIES OUTPUT_NAME evalt)
target_link_libraries(evalt_cli PRIVATE evalt::evalt CLI11::CLI11)
evalt_set_warnings(evalt_cli)
install(TARGETS evalt_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
