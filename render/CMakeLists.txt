# render/: offscreen OSMesa frames, PNG stills, MP4 video, SVG plots and the HTML run report.
# Depends on models/ and scenes/ only; reads trajectories and plan reports from their files.
#
# OSMesa and FFmpeg are opened at run time (dlopen) by the first frame or video, not linked:
# linked, they and what they pull in (LLVM, Z3, every codec) were mapped and relocated at the
# start of every command, 79 MB resident before a plan had begun (docs/performance.md,
# "Memory"). Only their headers are used at build time; libpng stays linked (4 MB with the rest).
pkg_check_modules(FIBERTWIN_RENDER_PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(FIBERTWIN_RENDER_OPENED REQUIRED osmesa libavcodec libavformat libswscale
  libavutil)

# The soname each library is opened by: the one it was built against (libOSMesa.so ->
# libOSMesa.so.8 -> libOSMesa.so.8.0.0 gives libOSMesa.so.8).
function(fibertwin_soname library out)
  find_library(path_${library} ${library} HINTS ${FIBERTWIN_RENDER_OPENED_LIBRARY_DIRS} REQUIRED)
  file(REAL_PATH "${path_${library}}" real)
  get_filename_component(name "${real}" NAME)
  if(NOT name MATCHES "^(lib.+\\.so\\.[0-9]+)")
    message(FATAL_ERROR "render: cannot tell the soname of ${real}")
  endif()
  set(${out} "${CMAKE_MATCH_1}" PARENT_SCOPE)
endfunction()
fibertwin_soname(OSMesa soname_osmesa)
fibertwin_soname(avcodec soname_avcodec)
fibertwin_soname(avformat soname_avformat)
fibertwin_soname(avutil soname_avutil)
fibertwin_soname(swscale soname_swscale)

add_library(fibertwin_render STATIC
  image.cpp state.cpp renderer.cpp video.cpp movie.cpp report.cpp
  internal/gl_context.cpp internal/ffmpeg_api.cpp internal/font.cpp internal/plots.cpp
  internal/shared_library.cpp internal/body_mesh.cpp)
target_link_libraries(fibertwin_render PUBLIC fibertwin_scenes
  PRIVATE PkgConfig::FIBERTWIN_RENDER_PNG nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_definitions(fibertwin_render PRIVATE
  FIBERTWIN_SONAME_OSMESA="${soname_osmesa}"
  FIBERTWIN_SONAME_AVCODEC="${soname_avcodec}"
  FIBERTWIN_SONAME_AVFORMAT="${soname_avformat}"
  FIBERTWIN_SONAME_AVUTIL="${soname_avutil}"
  FIBERTWIN_SONAME_SWSCALE="${soname_swscale}")
# Third-party headers as SYSTEM, so that -Werror -Wconversion applies to our code only.
foreach(deps FIBERTWIN_RENDER_PNG FIBERTWIN_RENDER_OPENED)
  if(${deps}_INCLUDE_DIRS)
    target_include_directories(fibertwin_render SYSTEM PRIVATE ${${deps}_INCLUDE_DIRS})
  endif()
endforeach()
fibertwin_internal_access(fibertwin_render render)
