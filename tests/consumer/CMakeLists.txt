cmake_minimum_required(VERSION 3.22)
project(evalt_consumer LANGUAGES CXX)
find_package(evalt 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE evalt::evalt)
target_compile_options(consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)  # public headers stay warning-free for users
