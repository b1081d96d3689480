fibertwin_test(test_scenes test_readers.cpp test_moons.cpp test_generate.cpp test_plannable.cpp test_waveform.cpp test_move_table.cpp test_as_built.cpp)
