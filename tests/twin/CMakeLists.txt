# The twin's tests: Bullet contacts against the swept reference checker, replay tracking, and the
# closed loop with faults.
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(test_twin test_twin.cpp)
target_link_libraries(test_twin PRIVATE fibertwin_twin GTest::gtest_main)
target_compile_definitions(test_twin PRIVATE FIBERTWIN_SHARED_DIR="${FIBERTWIN_SHARED_DIR}")
gtest_discover_tests(test_twin DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
