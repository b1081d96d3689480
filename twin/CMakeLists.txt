# twin/: the digital twin, a Bullet 3 world (double precision, lengths in mm) that validates
# trajectories by contact and runs the planner in closed loop.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)

add_library(fibertwin_twin STATIC twin.cpp replay.cpp closed_loop.cpp faults.cpp report.cpp monte_carlo.cpp internal/checkpoint.cpp)
target_link_libraries(fibertwin_twin PUBLIC fibertwin_planner PRIVATE PkgConfig::BULLET
  nlohmann_json::nlohmann_json fibertwin_flags)
# Bullet's headers are not -Wconversion/-Wshadow clean: include them as system headers.
target_include_directories(fibertwin_twin SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
fibertwin_internal_access(fibertwin_twin twin)
