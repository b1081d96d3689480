fibertwin_test(test_cli test_commands.cpp test_progress.cpp test_way_back.cpp test_decollide.cpp test_export.cpp)
target_link_libraries(test_cli PRIVATE util)  # forkpty: the progress line on a pseudo-terminal
target_compile_definitions(test_cli PRIVATE FIBERTWIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
