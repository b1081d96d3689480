# The twin's tests: Bullet contacts against the swept reference checker, replay tracking, the
# closed loop with every fault kind, and a real MOONS 2016 field (skipped without shared/data).
fibertwin_test(test_twin test_bodies.cpp test_twin.cpp test_resume.cpp test_obstacles.cpp test_as_built.cpp test_dynamics.cpp)
target_link_libraries(test_twin PRIVATE fibertwin_twin nlohmann_json::nlohmann_json)
