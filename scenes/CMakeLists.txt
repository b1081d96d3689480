# scenes/: layouts, target fields, trajectories and their file formats; generated scenes.
add_library(fibertwin_scenes STATIC
  scene.cpp as_built.cpp validate.cpp moons.cpp sdssv.cpp desi.cpp pfs.cpp yanny.cpp recorded.cpp trajectory.cpp waveform.cpp point_paths.cpp move_table.cpp atomic_file.cpp neighbours.cpp generate.cpp internal/csv.cpp)
target_link_libraries(fibertwin_scenes PUBLIC fibertwin_models PRIVATE nlohmann_json::nlohmann_json)
fibertwin_internal_access(fibertwin_scenes scenes)
