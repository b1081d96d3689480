# models/: kinematics, envelopes, motor limits and the built-in instrument models.
set(entries "")
foreach(name moons desi pfs sdssv)
  set(file ${CMAKE_CURRENT_SOURCE_DIR}/builtin/${name}.json)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
  file(READ ${file} text)
  string(APPEND entries "      {\"${name}\", R\"fibertwin_json(${text})fibertwin_json\"},\n")
endforeach()
set(FIBERTWIN_BUILTIN_ENTRIES "${entries}")
configure_file(internal/builtin_models.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_models.cpp @ONLY)

add_library(fibertwin_models STATIC
  bodies.cpp drive.cpp error.cpp input_file.cpp model.cpp kinematics.cpp envelope.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_models.cpp)
target_link_libraries(fibertwin_models PUBLIC fibertwin_flags Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json)
fibertwin_internal_access(fibertwin_models models)
