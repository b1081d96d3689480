fibertwin_test(test_planner test_zones.cpp test_small_scenes.cpp test_fields.cpp)
