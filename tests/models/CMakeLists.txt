fibertwin_test(test_models test_kinematics.cpp test_model_files.cpp test_envelope.cpp)
