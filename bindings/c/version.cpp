// The library's version: the engine's (strand/version.hpp, project(VERSION)).
#include "strand/version.hpp"
#include "boundary.hpp"

extern "C" {

const char* strand_version(void) {
  return strand::version();
}

strand_status strand_version_numbers(int* major, int* minor, int* patch) {
  return strand::capi::guarded([&] {
    if (major) *major = STRAND_VERSION_MAJOR;
    if (minor) *minor = STRAND_VERSION_MINOR;
    if (patch) *patch = STRAND_VERSION_PATCH;
  });
}

}  // extern "C"
