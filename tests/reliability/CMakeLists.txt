# Reliability: bad input through the CLI (message and exit code per class), atomic outputs under
# SIGKILL, numerical safety on degenerate scenes, property tests on random small scenes, and the
# replay of the fuzzers' regression inputs; the one read gate of every reader.
fibertwin_test(test_reliability test_bad_input.cpp test_atomic.cpp test_numerics.cpp
  test_properties.cpp test_fuzz_regressions.cpp test_read_gate.cpp test_temp_files.cpp)
target_link_libraries(test_reliability PRIVATE nlohmann_json::nlohmann_json fibertwin_twin
  fibertwin_render)
target_compile_definitions(test_reliability PRIVATE
  FIBERTWIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FIBERTWIN_FUZZ_REGRESSIONS="${CMAKE_SOURCE_DIR}/tests/fuzz_regressions")
target_link_libraries(test_reliability PRIVATE fibertwin_fuzz_targets)
# The checkpoint reader is one of the gated readers (test_read_gate.cpp).
fibertwin_internal_access(test_reliability twin)

# Every internal/ header refuses a target without access (the #error of fibertwin_internal_access):
# a header added without the guard, or a guard that no longer stops, fails its test.
file(GLOB internal_headers RELATIVE ${CMAKE_SOURCE_DIR} CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/*/internal/*.h)
foreach(header ${internal_headers})
  add_test(NAME PrivateHeaders.${header}
    COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -E -o /dev/null -I${CMAKE_SOURCE_DIR}
      ${CMAKE_SOURCE_DIR}/${header})
  set_tests_properties(PrivateHeaders.${header} PROPERTIES
    PASS_REGULAR_EXPRESSION "internal/ is private to")
endforeach()
