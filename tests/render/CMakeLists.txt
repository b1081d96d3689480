# Tests of render/: frames, colours, the MP4 (decoded with libavformat) and the HTML report
# (loaded in headless Chromium when /usr/bin/chromium is installed).
pkg_check_modules(FIBERTWIN_TEST_AV REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil)
fibertwin_test(test_render test_render.cpp)
target_link_libraries(test_render PRIVATE fibertwin_render PkgConfig::FIBERTWIN_TEST_AV)
get_target_property(av_includes PkgConfig::FIBERTWIN_TEST_AV INTERFACE_INCLUDE_DIRECTORIES)
if(av_includes)
  target_include_directories(test_render SYSTEM PRIVATE ${av_includes})
endif()
