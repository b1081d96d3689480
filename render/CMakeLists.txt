# render/: offscreen OSMesa frames, PNG stills, MP4 video, SVG plots and the HTML run report.
# Depends on models/ and scenes/ only; reads trajectories and plan reports from their files.
pkg_check_modules(FIBERTWIN_RENDER_DEPS REQUIRED IMPORTED_TARGET
  osmesa libpng libavcodec libavformat libswscale libavutil)

add_library(fibertwin_render STATIC
  image.cpp state.cpp renderer.cpp video.cpp movie.cpp report.cpp
  internal/gl_context.cpp internal/font.cpp internal/plots.cpp)
target_link_libraries(fibertwin_render PUBLIC fibertwin_scenes
  PRIVATE PkgConfig::FIBERTWIN_RENDER_DEPS nlohmann_json::nlohmann_json)
# Third-party headers as SYSTEM, so that -Werror -Wconversion applies to our code only.
get_target_property(deps_includes PkgConfig::FIBERTWIN_RENDER_DEPS INTERFACE_INCLUDE_DIRECTORIES)
if(deps_includes)
  target_include_directories(fibertwin_render SYSTEM PRIVATE ${deps_includes})
endif()
fibertwin_internal_access(fibertwin_render render)
