# tools/: the fibertwin command, which ties the libraries together.
add_executable(fibertwin fibertwin/main.cpp fibertwin/scene_options.cpp fibertwin/cmd_plan.cpp
  fibertwin/cmd_check.cpp fibertwin/cmd_scene.cpp fibertwin/cmd_bench.cpp)
target_link_libraries(fibertwin PRIVATE fibertwin_planner CLI11::CLI11 nlohmann_json::nlohmann_json)
# render/report commands (render/): offscreen frames, video and the HTML run report.
target_sources(fibertwin PRIVATE fibertwin/cmd_render.cpp fibertwin/cmd_report.cpp)
target_link_libraries(fibertwin PRIVATE fibertwin_render)
# validate/twin commands (twin/): the Bullet digital twin.
target_sources(fibertwin PRIVATE fibertwin/cmd_validate.cpp fibertwin/cmd_twin.cpp)
target_link_libraries(fibertwin PRIVATE fibertwin_twin)
# regress command: recorded fields (scenes/fields/) replayed through the planner, checker and twin.
target_sources(fibertwin PRIVATE fibertwin/cmd_regress.cpp fibertwin/regress_runner.cpp
  fibertwin/cmd_campaign.cpp)
target_compile_definitions(fibertwin PRIVATE FIBERTWIN_FIELDS_DIR="${CMAKE_SOURCE_DIR}/scenes/fields"
  FIBERTWIN_SHARED_DATA="${FIBERTWIN_SHARED_DIR}/data")
