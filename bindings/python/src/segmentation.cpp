// strand.frangi (single and multi-scale, optionally with the directional
// blur) and strand.directional_blur, through the engine's one-call
// functions on a Device (cpu when None).
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "arrays.hpp"
#include "bindings.hpp"
#include "device.hpp"
#include "params.hpp"
#include "strand/pipeline.hpp"
#include "strand/segmentation.hpp"
#include "strand/stages.hpp"
#include "timings.hpp"

namespace py = pybind11;

namespace strand::python {
namespace {

py::dict frangi(const py::array& image, Device* device, const std::string& layout,
                const std::optional<BlurParams>& blur, const py::kwargs& params) {
  const FrangiParams frangi = paramsFromKwargs<FrangiParams>("FrangiParams", params);
  ArrayView view = viewOfArray(image, "frangi image", layout);
  SegmentationResult r;
  {
    py::gil_scoped_release release;
    std::unique_ptr<Backend> fallback;
    Backend& backend = backendOf(device, fallback);
    r = segment(backend, toGreyImage(view.view, "frangi image"), frangi, blur);
  }
  py::dict out;
  out["vesselness"] = arrayOf(std::move(r.vesselness));
  out["direction"] = arrayOf(std::move(r.direction));
  out["scale"] = arrayOf(std::move(r.scale));
  if (blur) out["blurred_direction"] = arrayOf(std::move(r.blurred));
  out["timings"] = timingsDict(r.timings);
  return out;
}

py::array directionalBlur(const py::array& direction, Device* device, const py::kwargs& params) {
  const BlurParams blur = paramsFromKwargs<BlurParams>("BlurParams", params);
  Image field = imageOfArray(direction, 2, "directional_blur direction");
  FrameResult r;
  {
    py::gil_scoped_release release;
    std::unique_ptr<Backend> fallback;
    Backend& backend = backendOf(device, fallback);
    PipelineOptions opt;
    opt.inputs = {{"direction", 2}};
    opt.framesInFlight = 1;
    opt.warmupFrames = 0;
    opt.readback = {"blurred_direction"};
    Pipeline p(backend, field.width(), field.height(), opt);
    p.add(makeDirectionalBlurStage(blur));
    r = p.wait(p.submit({{"direction", field}}));
  }
  return arrayOf(std::move(r.outputs.at("blurred_direction")));
}

}  // namespace

void bindSegmentation(py::module_& m) {
  m.def(
      "frangi",
      [](const py::array& image, Device* device, const std::string& layout, std::optional<BlurParams> blur,
         const py::kwargs& params) { return frangi(image, device, layout, blur, params); },
      py::arg("image"), py::kw_only(), py::arg("device") = py::none(), py::arg("layout") = "",
      py::arg("blur") = py::none(),
      "Frangi vesselness of a uint8/uint16/float32 grey or colour image (scaled to [0,1], colour to luma).\n"
      "Keywords: FrangiParams' (sigmas, beta, c, polarity); device (cpu when None); layout of a colour\n"
      "array ('rgb', 'bgr', 'rgba', 'bgra'); blur: a BlurParams to also blur the direction field.\n"
      "Returns {'vesselness': HxW, 'direction': HxWx2 (v1 V), 'scale': HxW (index of the winning sigma),\n"
      "['blurred_direction': HxWx2,] 'timings': {stage: ms}}.");
  m.def(
      "directional_blur",
      [](const py::array& direction, Device* device, const py::kwargs& params) {
        return directionalBlur(direction, device, params);
      },
      py::arg("direction"), py::kw_only(), py::arg("device") = py::none(),
      "Directional blur of an HxWx2 float32 direction field (frangi's 'direction'). Keywords: BlurParams'\n"
      "(sigma, mode); device (cpu when None). Returns HxWx2 float32.");
}

}  // namespace strand::python
