cmake_minimum_required(VERSION 3.25)
project(fibertwin VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(FIBERTWIN_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(FIBERTWIN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FIBERTWIN_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(FIBERTWIN_FUZZ "Build the libFuzzer targets in fuzz/ (clang; implies the sanitizers)" OFF)
option(FIBERTWIN_PYTHON "Build the Python module (tools/python; pybind11-dev, python3-dev)" OFF)
option(FIBERTWIN_MPI "Build fibertwin-mpi, campaigns over MPI ranks (libopenmpi-dev)" ON)
if(FIBERTWIN_PYTHON)
  # The libraries go into a shared module: position-independent code, and no interposition of
  # their own functions (else -fPIC stops GCC inlining across them: the same code, slower).
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
set(FIBERTWIN_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH
    "The shared/ folder with the real data sets (read in place, never copied)")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)

# Warnings are errors in project code; -ffp-contract=off keeps results identical between
# builds (no fused multiply-adds where the source does not ask for them).
add_library(fibertwin_flags INTERFACE)
target_compile_options(fibertwin_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wconversion -Wno-sign-conversion -Werror -ffp-contract=off
  $<$<BOOL:${FIBERTWIN_PYTHON}>:-fno-semantic-interposition>)
target_include_directories(fibertwin_flags INTERFACE ${CMAKE_SOURCE_DIR})
if(FIBERTWIN_FUZZ)
  # Every library is instrumented for coverage; the executables link libFuzzer's main.
  target_compile_options(fibertwin_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(fibertwin_flags INTERFACE -fsanitize=address,undefined)
elseif(FIBERTWIN_SANITIZE)
  # -Wno-maybe-uninitialized: GCC 12 with -fsanitize at -O1 warns inside libstdc++'s own
  # std::regex and std::function (false positives; the release build keeps the warning).
  target_compile_options(fibertwin_flags INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -Wno-maybe-uninitialized)
  target_link_options(fibertwin_flags INTERFACE -fsanitize=address,undefined)
endif()

# A library's internal/ headers are private to it: each stops with #error unless the target that
# includes it defines FIBERTWIN_INTERNAL_<LIBRARY>, which only the library and its tests do.
function(fibertwin_internal_access target)
  foreach(library ${ARGN})
    string(TOUPPER ${library} upper)
    target_compile_definitions(${target} PRIVATE FIBERTWIN_INTERNAL_${upper})
  endforeach()
endfunction()

add_subdirectory(models)
add_subdirectory(scenes)
add_subdirectory(planner)
add_subdirectory(render)
add_subdirectory(twin)
add_subdirectory(tools)
add_subdirectory(fuzz)

if(FIBERTWIN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FIBERTWIN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
