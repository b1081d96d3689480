
add_subdirectory(twin)
add_subdirectory(render)
