# Language bindings of the engine, one line each. A binding whose toolchain
# is missing skips itself, so the rest of the project still builds.
add_subdirectory(python)
