
add_subdirectory(twin)
