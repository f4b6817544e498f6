// strand.optical_flow: Brox 2004 dense flow between two frames.
#include <string>

#include "arrays.hpp"
#include "bindings.hpp"
#include "device.hpp"
#include "params.hpp"

namespace py = pybind11;

namespace strand::python {

void bindFlow(py::module_& m) {
  m.def(
      "optical_flow",
      [](const py::array& frame1, const py::array& frame2, Device* device, const std::string& layout,
         const py::kwargs& kwargs) {
        const FlowParams params = paramsFromKwargs<FlowParams>("FlowParams", kwargs);
        ArrayView a = viewOfArray(frame1, "optical_flow frame1", layout);
        ArrayView b = viewOfArray(frame2, "optical_flow frame2", layout);
        Image flow;
        {
          py::gil_scoped_release release;
          std::unique_ptr<Backend> fallback;
          Backend& backend = backendOf(device, fallback);
          flow = estimateFlow(backend, toGreyImage(a.view, "optical_flow frame1"),
                              toGreyImage(b.view, "optical_flow frame2"), params);
        }
        return arrayOf(std::move(flow));
      },
      py::arg("frame1"), py::arg("frame2"), py::kw_only(), py::arg("device") = py::none(),
      py::arg("layout") = "",
      "Dense optical flow from frame1 to frame2 (uint8/uint16/float32, grey or colour, the same size):\n"
      "an HxWx2 float32 array (u right, v down, pixels). Keywords: FlowParams' (alpha, gamma, epsilon, eta,\n"
      "presmooth, min_level_size, levels, outer_iterations, inner_iterations, sor_iterations, omega, "
      "border;\n"
      "the engine's defaults); device (cpu when None); layout of colour arrays.");
}

}  // namespace strand::python
