cmake_minimum_required(VERSION 3.25)
# C is needed: idlc generates C sources that do not compile as C++.
project(gtos VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GTOS_NATIVE "Tune for the build host's CPU (-march=native)" ON)
option(GTOS_BUILD_TESTS "Build unit and integration tests" ON)
option(GTOS_BUILD_BENCHMARKS "Build Google Benchmark programs under tests/bench" ON)
set(GTOS_SKIP_AREAS "" CACHE STRING "Areas of common/ (and their tests) to leave out of this build, e.g. \"nn;game\"")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Warnings on for our code. FP contraction off everywhere: a fused multiply-add changes the
# last bits of results, and runs must be bitwise identical on hosts with and without FMA.
add_library(gtos_options INTERFACE)
target_compile_options(gtos_options INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual -Wconversion -Wno-sign-conversion>
  -ffp-contract=off)
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  target_compile_options(gtos_options INTERFACE -O3)
endif()
if(GTOS_NATIVE)
  target_compile_options(gtos_options INTERFACE -march=native)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CycloneDDS 0.10 REQUIRED)
find_package(Threads REQUIRED)

# The build's identity on the bus: workers of another build are not given tasks (their results
# could differ in the last bits). The git commit at configure time, else the project version.
execute_process(COMMAND git describe --always --dirty --abbrev=12 WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE GTOS_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _gtos_git_rc)
if(_gtos_git_rc EQUAL 0 AND GTOS_GIT_DESCRIBE)
  set(GTOS_SOFTWARE_VERSION "${PROJECT_VERSION}+${GTOS_GIT_DESCRIBE}")
else()
  set(GTOS_SOFTWARE_VERSION "${PROJECT_VERSION}")
endif()

# Where the shipped data lives (tracks, agents, presets, DDS configs) in the source tree. Programs
# run from the build tree look here by default; installed ones in share/gtos (install_dirs.h,
# deploy/install.cmake). --track always takes an explicit folder.
set(GTOS_DEPLOY_DIR ${CMAKE_SOURCE_DIR}/deploy)
include(GNUInstallDirs)

# Stage units: gtos_stage() / gtos_stage_run() and the generated registration (docs/stages.md).
include(cmake/GtosStage.cmake)

add_subdirectory(idl)
add_subdirectory(common)
# The role programs and the user's `gtos` command: each links common/ and idl/ only, never
# another of them (tests/layering/).
add_subdirectory(coordinator)
add_subdirectory(worker)
add_subdirectory(trainer)
add_subdirectory(cli)

if(GTOS_BUILD_TESTS OR GTOS_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(tests)
endif()

# cmake --install and the Debian package (CPack).
include(deploy/install.cmake)
