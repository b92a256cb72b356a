cmake_minimum_required(VERSION 3.25)
project(leadtime VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_package(Boost 1.74 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)                     # logging (libspdlog-dev)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MINIZIP REQUIRED IMPORTED_TARGET minizip)  # zip archives of exports (libminizip-dev)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow)
# lld, where installed, links the programs with their debug information in
# about a third of the time GNU ld takes (leadtime-server: 1.8 s of CPU
# against 5.3 s).
find_program(LEADTIME_LLD ld.lld)
if(LEADTIME_LLD)
  add_link_options(-fuse-ld=lld)
endif()

# Where the running programs find the migrations, the built console and the
# data files (maps, protocols, throw patterns, calibrations: shared/data/)
# unless told otherwise by config or flag.
set(LEADTIME_MIGRATIONS_DIR "${CMAKE_SOURCE_DIR}/migrations")
set(LEADTIME_WEB_ROOT "${CMAKE_SOURCE_DIR}/web/dist")
set(LEADTIME_DATA_DIR "${CMAKE_SOURCE_DIR}/shared/data")

# By where each program runs: the session server (server/), the operator's
# machine beside the browser (web/bridge/: leadtime-bridge), the robot's site
# (robot_agent/); test clients are built with the tests (tests/subject/).
add_subdirectory(shared)
add_subdirectory(server)
add_subdirectory(robot_agent)
add_subdirectory(web/bridge)

option(LEADTIME_BENCHMARKS "Build the benchmark programs (tests/bench/)" ON)
option(LEADTIME_UNITY_TESTS "Compile the unit tests eight files to a compiler run (unity build)" ON)

include(CTest)
if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()
