# Bindings of the engine for embedding, one line each.
add_subdirectory(c)  # libstrand_c.so and strand.h
add_subdirectory(gstreamer)  # libgststrand.so; skipped inside without the GStreamer dev packages
