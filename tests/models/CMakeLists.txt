fibertwin_test(test_models test_bodies.cpp test_kinematics.cpp test_model_files.cpp test_envelope.cpp test_json_integer.cpp)
target_link_libraries(test_models PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_models PRIVATE FIBERTWIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
fibertwin_internal_access(test_models models)
