// The parts of the `strand` Python module, one binding function per file
// (module.cpp calls them in order: errors first, since the others raise them).
#pragma once

#include <pybind11/pybind11.h>

namespace strand::python {

void bindErrors(pybind11::module_& m);        // errors.cpp
void bindArrays(pybind11::module_& m);        // arrays.cpp: the no-copy probes
void bindDevices(pybind11::module_& m);       // device.cpp
void bindParams(pybind11::module_& m);        // params.cpp
void bindSegmentation(pybind11::module_& m);  // segmentation.cpp
void bindFlow(pybind11::module_& m);          // flow.cpp
void bindGeometry(pybind11::module_& m);      // geometry.cpp
void bindPipeline(pybind11::module_& m);      // pipeline.cpp

}  // namespace strand::python
