// PYBIND11_MODULE of strand._strand; strand/__init__.py re-exports it.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "strand/version.hpp"

PYBIND11_MODULE(_strand, m) {
  m.doc() = "Strand: thin-structure segmentation, optical flow and stereo geometry on cpu, Vulkan and OpenCL";
  m.attr("__version__") = strand::version();
  strand::python::bindErrors(m);
  strand::python::bindArrays(m);
  strand::python::bindDevices(m);
  strand::python::bindParams(m);
  strand::python::bindSegmentation(m);
  strand::python::bindFlow(m);
  strand::python::bindGeometry(m);
  strand::python::bindPipeline(m);
}
