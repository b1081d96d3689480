# The GoogleTest suite, mirroring the library folders. Tests that need ../shared/data skip with a
# clear message when it is absent.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(fibertwin_testing STATIC testing/helpers.cpp)
target_link_libraries(fibertwin_testing PUBLIC fibertwin_planner GTest::gtest)
target_compile_definitions(fibertwin_testing PUBLIC
  FIBERTWIN_SHARED_DIR="${FIBERTWIN_SHARED_DIR}"
  FIBERTWIN_BINARY="$<TARGET_FILE:fibertwin>")

# fibertwin_test(NAME SOURCES... [LABELS label...]): one test executable, its cases discovered
# by ctest. Label `heavy`: the longest tests, left out of the sanitizer run (tools/test).
function(fibertwin_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LABELS")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE fibertwin_testing GTest::gtest_main)
  add_dependencies(${name} fibertwin)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS "${arg_LABELS}")
endfunction()

add_subdirectory(models)
add_subdirectory(scenes)
add_subdirectory(planner)
add_subdirectory(cli)
add_subdirectory(twin)
add_subdirectory(render)
add_subdirectory(regress)
add_subdirectory(reliability)
if(FIBERTWIN_PYTHON)
  add_subdirectory(python)
endif()
