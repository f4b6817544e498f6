// The stages' Params as Python classes (strand.FrangiParams, BlurParams,
// FlowParams): keyword constructors whose defaults are read from the C++
// structs, validated on construction. The one-call functions take the same
// keywords (**params) and build these.
#pragma once

#include <pybind11/pybind11.h>

#include "strand/directional_blur.hpp"
#include "strand/frangi.hpp"
#include "strand/optical_flow.hpp"

namespace strand::python {

// P(**kwargs) through the bound class, so the keywords, defaults and checks
// are those of the class.
template <class P>
P paramsFromKwargs(const char* cls, const pybind11::kwargs& kwargs) {
  return pybind11::module_::import("strand._strand").attr(cls)(**kwargs).template cast<P>();
}

}  // namespace strand::python
