cmake_minimum_required(VERSION 3.22)
project(grtc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(Dependencies)

# Warnings as errors for our own targets only (third-party headers are SYSTEM).
function(grtc_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()

# Where the bundled scenes live, so tools and tests find them without hard-coded paths.
set(GRTC_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

enable_testing()
add_subdirectory(lcmtypes)
add_subdirectory(common)
add_subdirectory(simulator)
add_subdirectory(planner)
add_subdirectory(messaging)
add_subdirectory(robot_bridge)
add_subdirectory(operator_console)
add_subdirectory(bench)
add_subdirectory(tools)
add_subdirectory(tests)
