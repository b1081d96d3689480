# planner/: the DNF planner (Eigen only, no Bullet), its guard, the checker and reports.
add_library(fibertwin_planner STATIC
  problem.cpp param_table.cpp planner.cpp diagnose.cpp plan.cpp decollide.cpp drive.cpp point_export.cpp move_table_export.cpp internal/landing.cpp internal/leg_groups.cpp internal/descent.cpp internal/reverse.cpp internal/make_way.cpp internal/overlap.cpp internal/guard.cpp check.cpp report.cpp internal/zones.cpp internal/lattice.cpp internal/finish.cpp internal/pair_search.cpp internal/fold_through.cpp internal/timed_search.cpp internal/compact.cpp internal/greedy.cpp parallel.cpp)
target_link_libraries(fibertwin_planner PUBLIC fibertwin_scenes Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)
fibertwin_internal_access(fibertwin_planner planner)
