// Built with `pkg-config --cflags --libs strand` alone: checks that the
// headers and the library it runs with are the same version, then opens the
// cpu backend and prints its name.
#include <strand/device.hpp>
#include <strand/version.hpp>

#include <cstdio>
#include <cstring>
#include <exception>

int main() {
  if (std::strcmp(strand::version(), STRAND_VERSION_STRING) != 0) {
    std::fprintf(stderr, "version_check: headers are %s, library is %s\n", STRAND_VERSION_STRING,
                 strand::version());
    return 1;
  }
  try {
    strand::DeviceRequest request;
    request.backend = "cpu";
    const auto backend = strand::createBackend(request);
    std::printf("strand %s on %s\n", strand::version(), backend->info().name.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "version_check: %s\n", e.what());
    return 1;
  }
}
