# Tests of render/: frames, colours, the MP4 (decoded with libavformat) and the HTML report
# (loaded in headless Chromium when /usr/bin/chromium is installed).
pkg_check_modules(FIBERTWIN_TEST_AV REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil)
fibertwin_test(test_render test_render.cpp test_shared_library.cpp)
fibertwin_internal_access(test_render render)
target_link_libraries(test_render PRIVATE fibertwin_render PkgConfig::FIBERTWIN_TEST_AV)
get_target_property(av_includes PkgConfig::FIBERTWIN_TEST_AV INTERFACE_INCLUDE_DIRECTORIES)
if(av_includes)
  target_include_directories(test_render SYSTEM PRIVATE ${av_includes})
endif()

# OSMesa and FFmpeg are opened by the first frame or video (render/CMakeLists.txt), so that a
# command that renders nothing does not map them: the program must not need them at start-up.
find_program(FIBERTWIN_READELF readelf)
if(FIBERTWIN_READELF)
  add_test(NAME Render.TheProgramStartsWithoutOSMesaOrFFmpeg
           COMMAND ${FIBERTWIN_READELF} -d $<TARGET_FILE:fibertwin>)
  set_tests_properties(Render.TheProgramStartsWithoutOSMesaOrFFmpeg PROPERTIES
    PASS_REGULAR_EXPRESSION "NEEDED.*libstdc"
    FAIL_REGULAR_EXPRESSION "libOSMesa|libavcodec|libavformat|libavutil|libswscale")
endif()
