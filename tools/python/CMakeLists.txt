# The Python package: the module fibertwin._core (pybind11, Debian's pybind11-dev) and the pure
# Python files beside it, laid out in ${CMAKE_BINARY_DIR}/python so that the tests import the
# build tree; setup.py at the top installs the same files (README: Python).
find_package(Python3 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

set(package_dir ${CMAKE_BINARY_DIR}/python/fibertwin)
# NO_EXTRAS: no LTO and no stripping, so the module runs the same object code as the command.
pybind11_add_module(fibertwin_python MODULE NO_EXTRAS module.cpp)
set_target_properties(fibertwin_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${package_dir} CXX_VISIBILITY_PRESET hidden)
target_link_libraries(fibertwin_python PRIVATE fibertwin_cli nlohmann_json::nlohmann_json
  fibertwin_flags)
target_compile_definitions(fibertwin_python PRIVATE
  FIBERTWIN_SHARED_DATA="${FIBERTWIN_SHARED_DIR}/data")
foreach(file __init__.py __main__.py)
  configure_file(fibertwin/${file} ${package_dir}/${file} COPYONLY)
endforeach()
