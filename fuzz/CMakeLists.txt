# fuzz/: the fuzz targets as a library (always built: tests/reliability replays the regression
# inputs of tests/fuzz_regressions/ through it), and with -DFIBERTWIN_FUZZ=ON (clang only) one
# libFuzzer executable per target, fuzz_<target>. tools/fuzz builds and runs them.
add_library(fibertwin_fuzz_targets STATIC targets.cpp)
target_link_libraries(fibertwin_fuzz_targets PUBLIC fibertwin_twin PRIVATE nlohmann_json::nlohmann_json)

if(FIBERTWIN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FIBERTWIN_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  foreach(target layout targets trajectory model moons_paf moons_targets planner yanny recorded faults desi checkpoint sdssv_layout waveform pfs)
    add_executable(fuzz_${target} fuzz_main.cpp)
    target_compile_definitions(fuzz_${target} PRIVATE FIBERTWIN_FUZZ_TARGET="${target}")
    target_link_libraries(fuzz_${target} PRIVATE fibertwin_fuzz_targets)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
  add_executable(fuzz_seeds seeds.cpp)
  target_link_libraries(fuzz_seeds PRIVATE fibertwin_fuzz_targets)
  target_link_options(fuzz_seeds PRIVATE -fsanitize=address,undefined)
endif()
