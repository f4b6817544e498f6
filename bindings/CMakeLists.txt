# Language bindings of the engine, one line each.
add_subdirectory(c)
