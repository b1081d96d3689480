fibertwin_test(test_planner test_parallel.cpp test_zones.cpp test_small_scenes.cpp test_reverse.cpp test_diagnose.cpp test_finish.cpp test_timed_search.cpp test_compact.cpp test_greedy.cpp test_decollide.cpp test_drive.cpp test_move_table.cpp)
fibertwin_internal_access(test_planner planner)
target_compile_definitions(test_planner PRIVATE FIBERTWIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# The full focal planes (1051 positioners, ten plans): minutes under the sanitizers, where
# tools/test leaves label `heavy` out, so that build does not compile them (CI time).
if(NOT FIBERTWIN_SANITIZE)
  fibertwin_test(test_planner_fields test_fields.cpp test_reverse_fields.cpp LABELS heavy)
  target_compile_definitions(test_planner_fields PRIVATE FIBERTWIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
