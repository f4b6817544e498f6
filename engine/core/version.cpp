#include "strand/version.hpp"

namespace strand {

const char* version() noexcept {
  return STRAND_VERSION_STRING;
}

}  // namespace strand
