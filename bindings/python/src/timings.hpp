// Stage timings as Python sees them: {label: milliseconds}, a repeated label
// summed (a stage's timer scopes in one frame).
#pragma once

#include <pybind11/pybind11.h>

#include <vector>

#include "strand/backend.hpp"

namespace strand::python {

inline pybind11::dict timingsDict(const std::vector<Timing>& timings) {
  pybind11::dict d;
  for (const Timing& t : timings) {
    pybind11::str key(t.label);
    d[key] = (d.contains(key) ? d[key].cast<double>() : 0.0) + t.ms;
  }
  return d;
}

}  // namespace strand::python
