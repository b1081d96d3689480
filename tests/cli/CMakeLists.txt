fibertwin_test(test_cli test_commands.cpp)
