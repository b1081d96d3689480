fibertwin_test(test_cli test_commands.cpp test_progress.cpp test_way_back.cpp test_decollide.cpp test_export.cpp test_mpi.cpp test_validate.cpp test_bodies.cpp)
target_link_libraries(test_cli PRIVATE util)  # forkpty: the progress line on a pseudo-terminal
target_compile_definitions(test_cli PRIVATE FIBERTWIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(TARGET fibertwin-mpi)
  target_compile_definitions(test_cli PRIVATE FIBERTWIN_MPI_BINARY="$<TARGET_FILE:fibertwin-mpi>")
  add_dependencies(test_cli fibertwin-mpi)
endif()
