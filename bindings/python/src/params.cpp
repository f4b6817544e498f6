#include "params.hpp"

#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "strand/error.hpp"

namespace py = pybind11;

namespace strand::python {
namespace {

Polarity parsePolarity(const std::string& s) {
  if (s == "bright") return Polarity::Bright;
  if (s == "dark") return Polarity::Dark;
  throw Error(ErrorCode::InvalidArgument, "polarity", "expected 'bright' or 'dark', got '" + s + "'");
}
BlurMode parseBlurMode(const std::string& s) {
  if (s == "sign") return BlurMode::Sign;
  if (s == "tensor") return BlurMode::Tensor;
  throw Error(ErrorCode::InvalidArgument, "mode", "expected 'sign' or 'tensor', got '" + s + "'");
}
FlowBorder parseBorder(const std::string& s) {
  if (s == "clamp") return FlowBorder::Clamp;
  if (s == "mirror") return FlowBorder::Mirror;
  throw Error(ErrorCode::InvalidArgument, "border", "expected 'clamp' or 'mirror', got '" + s + "'");
}

const char* nameOf(Polarity p) {
  return p == Polarity::Bright ? "bright" : "dark";
}
const char* nameOf(BlurMode m) {
  return m == BlurMode::Sign ? "sign" : "tensor";
}
const char* nameOf(FlowBorder b) {
  return b == FlowBorder::Clamp ? "clamp" : "mirror";
}

// c is a number or "auto" (max(S) / 2 per scale).
void setC(FrangiParams& p, const py::object& c) {
  if (py::isinstance<py::str>(c)) {
    const std::string s = c.cast<std::string>();
    require(s == "auto", ErrorCode::InvalidArgument, "c", "expected a number or 'auto', got '" + s + "'");
    p.cAuto = true;
    return;
  }
  p.cAuto = false;
  p.c = c.cast<float>();
}
py::object getC(const FrangiParams& p) {
  return p.cAuto ? py::object(py::str("auto")) : py::object(py::float_(p.c));
}

}  // namespace

void bindParams(py::module_& m) {
  const FrangiParams f{};
  py::class_<FrangiParams>(
      m, "FrangiParams",
      "Frangi vesselness: sigmas (pixels; several give the per-pixel maximum and the "
      "winning scale's index), beta, c (a number or 'auto'), polarity ('bright' ridges on "
      "dark, or 'dark').")
      .def(py::init(
               [](std::vector<float> sigmas, float beta, const py::object& c, const std::string& polarity) {
                 FrangiParams p;
                 p.sigmas = std::move(sigmas);
                 p.beta = beta;
                 setC(p, c);
                 p.polarity = parsePolarity(polarity);
                 p.validate();
                 return p;
               }),
           py::kw_only(), py::arg("sigmas") = f.sigmas, py::arg("beta") = f.beta,
           py::arg("c") = py::float_(f.c), py::arg("polarity") = nameOf(f.polarity))
      .def_readonly("sigmas", &FrangiParams::sigmas)
      .def_readonly("beta", &FrangiParams::beta)
      .def_property_readonly("c", &getC)
      .def_property_readonly("polarity", [](const FrangiParams& p) { return nameOf(p.polarity); })
      .def("__repr__", [](const FrangiParams& p) {
        std::string s = "FrangiParams(sigmas=[";
        for (std::size_t i = 0; i < p.sigmas.size(); ++i) s += (i ? ", " : "") + std::to_string(p.sigmas[i]);
        return s + "], beta=" + std::to_string(p.beta) + ", c=" + py::repr(getC(p)).cast<std::string>() +
               ", polarity='" + nameOf(p.polarity) + "')";
      });

  const BlurParams b{};
  py::class_<BlurParams>(m, "BlurParams",
                         "Directional blur of the direction field: sigma (window, pixels) and mode ('sign': "
                         "Jackson's Algorithm 1, or 'tensor').")
      .def(py::init([](float sigma, const std::string& mode) {
             BlurParams p;
             p.sigma = sigma;
             p.mode = parseBlurMode(mode);
             p.validate();
             return p;
           }),
           py::kw_only(), py::arg("sigma") = b.sigma, py::arg("mode") = nameOf(b.mode))
      .def_readonly("sigma", &BlurParams::sigma)
      .def_property_readonly("mode", [](const BlurParams& p) { return nameOf(p.mode); })
      .def("__repr__", [](const BlurParams& p) {
        return "BlurParams(sigma=" + std::to_string(p.sigma) + ", mode='" + nameOf(p.mode) + "')";
      });

  const FlowParams w{};
  py::class_<FlowParams>(
      m, "FlowParams",
      "Brox et al. 2004 optical flow on [0,1] grey frames; the defaults and their measurements "
      "are in docs/optical-flow.md.")
      .def(py::init([](float alpha, float gamma, float epsilon, float eta, float presmooth, int minLevelSize,
                       int levels, int outer, int inner, int sor, float omega, const std::string& border) {
             FlowParams p;
             p.alpha = alpha;
             p.gamma = gamma;
             p.epsilon = epsilon;
             p.eta = eta;
             p.presmooth = presmooth;
             p.minLevelSize = minLevelSize;
             p.levels = levels;
             p.outerIterations = outer;
             p.innerIterations = inner;
             p.sorIterations = sor;
             p.omega = omega;
             p.border = parseBorder(border);
             p.validate();
             return p;
           }),
           py::kw_only(), py::arg("alpha") = w.alpha, py::arg("gamma") = w.gamma,
           py::arg("epsilon") = w.epsilon, py::arg("eta") = w.eta, py::arg("presmooth") = w.presmooth,
           py::arg("min_level_size") = w.minLevelSize, py::arg("levels") = w.levels,
           py::arg("outer_iterations") = w.outerIterations, py::arg("inner_iterations") = w.innerIterations,
           py::arg("sor_iterations") = w.sorIterations, py::arg("omega") = w.omega,
           py::arg("border") = nameOf(w.border))
      .def_readonly("alpha", &FlowParams::alpha)
      .def_readonly("gamma", &FlowParams::gamma)
      .def_readonly("epsilon", &FlowParams::epsilon)
      .def_readonly("eta", &FlowParams::eta)
      .def_readonly("presmooth", &FlowParams::presmooth)
      .def_readonly("min_level_size", &FlowParams::minLevelSize)
      .def_readonly("levels", &FlowParams::levels)
      .def_readonly("outer_iterations", &FlowParams::outerIterations)
      .def_readonly("inner_iterations", &FlowParams::innerIterations)
      .def_readonly("sor_iterations", &FlowParams::sorIterations)
      .def_readonly("omega", &FlowParams::omega)
      .def_property_readonly("border", [](const FlowParams& p) { return nameOf(p.border); });
}

}  // namespace strand::python
