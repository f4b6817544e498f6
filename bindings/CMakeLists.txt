# Bindings of the engine for embedding, one line each. A binding whose
# toolchain is missing skips itself, so the rest of the project still builds.
add_subdirectory(c)  # libstrand_c.so and strand.h
add_subdirectory(gstreamer)  # libgststrand.so; skipped inside without the GStreamer dev packages
add_subdirectory(python)  # the strand module (pybind11); skipped inside without pybind11
