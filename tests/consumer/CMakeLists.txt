# A tiny downstream project: proves that an installed segstereo is usable with
# find_package(segstereo) + target_link_libraries(... segstereo::segstereo).
cmake_minimum_required(VERSION 3.18)
project(segstereo_consumer LANGUAGES CXX)
find_package(segstereo REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE segstereo::segstereo)
