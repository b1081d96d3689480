# Reliability: bad input through the CLI (message and exit code per class), atomic outputs under
# SIGKILL, numerical safety on degenerate scenes, property tests on random small scenes, and the
# replay of the fuzzers' regression inputs; the one read gate of every reader.
fibertwin_test(test_reliability test_bad_input.cpp test_atomic.cpp test_numerics.cpp
  test_properties.cpp test_fuzz_regressions.cpp test_read_gate.cpp)
target_link_libraries(test_reliability PRIVATE nlohmann_json::nlohmann_json fibertwin_twin
  fibertwin_render)
target_compile_definitions(test_reliability PRIVATE
  FIBERTWIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FIBERTWIN_FUZZ_REGRESSIONS="${CMAKE_SOURCE_DIR}/tests/fuzz_regressions")
target_link_libraries(test_reliability PRIVATE fibertwin_fuzz_targets)
