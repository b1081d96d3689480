# The Python package under pytest (Debian's python3-pytest), importing the build tree, and the
# package installed by pip into a fresh venv from the repository, offline.
add_test(NAME python.package
  COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python.package PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FIBERTWIN_BINARY=$<TARGET_FILE:fibertwin>"
  TIMEOUT 600)
add_test(NAME python.pip_install
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pip_install.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
    ${Python3_EXECUTABLE} $<TARGET_FILE:fibertwin>)
set_tests_properties(python.pip_install PROPERTIES TIMEOUT 600)
