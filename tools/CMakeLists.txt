# tools/: the fibertwin command, which ties the libraries together, and its Python face.
# fibertwin_cli is the whole command line as a library: the executable and the Python module
# (python -m fibertwin) run the same code.
add_library(fibertwin_cli STATIC fibertwin/run.cpp fibertwin/scene_options.cpp
  fibertwin/cmd_plan.cpp fibertwin/cmd_check.cpp fibertwin/cmd_scene.cpp fibertwin/cmd_model.cpp fibertwin/cmd_bench.cpp
  fibertwin/cmd_decollide.cpp fibertwin/cmd_export.cpp fibertwin/progress.cpp)
target_link_libraries(fibertwin_cli PUBLIC fibertwin_planner CLI11::CLI11
  PRIVATE nlohmann_json::nlohmann_json)
# render/report commands (render/): offscreen frames, video and the HTML run report.
target_sources(fibertwin_cli PRIVATE fibertwin/cmd_render.cpp fibertwin/cmd_report.cpp)
target_link_libraries(fibertwin_cli PUBLIC fibertwin_render)
# validate/twin commands (twin/): the Bullet digital twin.
target_sources(fibertwin_cli PRIVATE fibertwin/cmd_validate.cpp fibertwin/cmd_twin.cpp)
target_link_libraries(fibertwin_cli PUBLIC fibertwin_twin)
# regress command: recorded fields (scenes/fields/) replayed through the planner, checker and twin.
target_sources(fibertwin_cli PRIVATE fibertwin/cmd_regress.cpp fibertwin/regress_runner.cpp
  fibertwin/cmd_campaign.cpp)
target_compile_definitions(fibertwin_cli PRIVATE
  FIBERTWIN_FIELDS_DIR="${CMAKE_SOURCE_DIR}/scenes/fields"
  FIBERTWIN_SHARED_DATA="${FIBERTWIN_SHARED_DIR}/data")

add_executable(fibertwin fibertwin/main.cpp)
target_link_libraries(fibertwin PRIVATE fibertwin_cli)

# fibertwin-mpi: campaigns over MPI ranks (OpenMPI, libopenmpi-dev). Its own program, so that
# fibertwin itself never maps MPI; off without MPI, and in the sanitizer and fuzz builds.
if(FIBERTWIN_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    add_executable(fibertwin-mpi fibertwin/main_mpi.cpp)
    target_link_libraries(fibertwin-mpi PRIVATE fibertwin_cli MPI::MPI_CXX)
  else()
    message(STATUS "MPI not found: no fibertwin-mpi (tools/setup installs libopenmpi-dev)")
  endif()
endif()

if(FIBERTWIN_PYTHON)
  add_subdirectory(python)
endif()
