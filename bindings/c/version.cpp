// The library's version, from the project version (a compile definition).
#include "boundary.hpp"

extern "C" {

const char* strand_version(void) {
  return STRAND_C_VERSION;
}

strand_status strand_version_numbers(int* major, int* minor, int* patch) {
  return strand::capi::guarded([&] {
    if (major) *major = STRAND_C_VERSION_MAJOR;
    if (minor) *minor = STRAND_C_VERSION_MINOR;
    if (patch) *patch = STRAND_C_VERSION_PATCH;
  });
}

}  // extern "C"
