#include "strand/eval/backend_validation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <utility>

#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/eval/bench_inputs.hpp"
#include "strand/eval/orientation.hpp"
#include "strand/eval/stage_params_json.hpp"
#include "strand/eval/tolerances.hpp"
#include "strand/pipeline.hpp"
#include "strand/remap.hpp"
#include "strand/segmentation.hpp"

namespace strand::eval {

namespace {

const std::vector<std::string> kProjectPorts = {
    "left_pixel",    "left_jacobian_u", "left_jacobian_v", "left_tangent",     "left_normal",
    "left_binormal", "left_valid",      "right_pixel",     "right_jacobian_u", "right_jacobian_v",
    "right_tangent", "right_normal",    "right_binormal",  "right_valid"};
const std::vector<std::string> kDeprojectPorts = {"displacement", "coefficients", "deprojection_residual",
                                                  "deprojection_valid"};
const std::vector<std::string> kReprojectPorts = {"xyz", "xyz_valid"};

double maxAbsOf(const Image& a) {
  double m = 0;
  const std::size_t n = a.pixelCount() * static_cast<std::size_t>(a.channels());
  for (std::size_t i = 0; i < n; ++i) m = std::max(m, std::fabs(static_cast<double>(a.data()[i])));
  return m;
}

double maxAbsDiffOf(const Image& a, const Image& b) {
  require(a.width() == b.width() && a.height() == b.height() && a.channels() == b.channels(),
          ErrorCode::Internal, "validate", "outputs of different shapes");
  double m = 0;
  const std::size_t n = a.pixelCount() * static_cast<std::size_t>(a.channels());
  for (std::size_t i = 0; i < n; ++i)
    m = std::max(m, std::fabs(static_cast<double>(a.data()[i]) - static_cast<double>(b.data()[i])));
  return m;
}

// diff / scale, where a zero scale makes any difference infinite.
double relative(double diff, double scale) {
  if (scale > 0) return diff / scale;
  return diff == 0 ? 0.0 : std::numeric_limits<double>::infinity();
}

// The largest value once the worst `fraction` of them are set aside.
double largestBut(std::vector<double> values, double fraction) {
  if (values.empty()) return 0.0;
  const auto skip = static_cast<std::size_t>(fraction * static_cast<double>(values.size()));
  const auto at =
      values.begin() + static_cast<std::ptrdiff_t>(values.size() - 1 - std::min(skip, values.size() - 1));
  std::nth_element(values.begin(), at, values.end());
  return *at;
}

// Per pixel, min(|b - b_cpu|, |b + b_cpu|) / max |b_cpu|: the blurred
// field's sign is arbitrary.
std::vector<double> blurDifferences(const Image& ref, const Image& got) {
  const double scale = maxAbsOf(ref);
  std::vector<double> d(ref.pixelCount());
  for (std::size_t i = 0; i < ref.pixelCount(); ++i) {
    const double ax = ref.data()[2 * i], ay = ref.data()[2 * i + 1];
    const double bx = got.data()[2 * i], by = got.data()[2 * i + 1];
    d[i] = relative(std::min(std::hypot(ax - bx, ay - by), std::hypot(ax + bx, ay + by)), scale);
  }
  return d;
}

double differingValues(const Image& a, const Image& b) {
  double n = 0;
  const std::size_t count = a.pixelCount() * static_cast<std::size_t>(a.channels());
  for (std::size_t i = 0; i < count; ++i) n += a.data()[i] != b.data()[i] ? 1 : 0;
  return n;
}

// The worst port of max |o - o_cpu| / max(1, max |o_cpu|).
double worstPort(const std::map<std::string, Image>& ref, const std::map<std::string, Image>& got,
                 const std::vector<std::string>& ports) {
  double worst = 0;
  for (const auto& port : ports) {
    worst = std::max(worst, maxAbsDiffOf(ref.at(port), got.at(port)) / std::max(1.0, maxAbsOf(ref.at(port))));
  }
  return worst;
}

std::string formatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2e", v);
  return buf;
}

// The image moved by (dx, dy): bilinear, edges replicated (the remap stage on cpu).
Image shifted(const Image& img, float dx, float dy) {
  Image map(img.width(), img.height(), 2);
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      // moved(x, y) = img(x - dx, y - dy): the content moves by (dx, dy).
      map.at(x, y, 0) = static_cast<float>(x) - dx;
      map.at(x, y, 1) = static_cast<float>(y) - dy;
    }
  }
  auto cpu = createBackend({"cpu", "", false});
  RemapParams p;
  p.border = RemapBorder::Replicate;
  return runStageOnce(*cpu, makeRemapStage(p), {{"image", img}, {"map", map}}, {"remapped"}).at("remapped");
}

const char* modeName(BlurMode m) {
  return m == BlurMode::Sign ? "sign" : "tensor";
}

FrangiParams singleScale(const FrangiParams& p) {
  FrangiParams s = p;
  s.sigmas = {p.sigmas[p.sigmas.size() / 2]};
  return s;
}

FrangiParams multiScale(const FrangiParams& p) {
  FrangiParams m = p;
  if (p.sigmas.size() == 1) m.sigmas = {p.sigmas[0] / 1.5f, p.sigmas[0], p.sigmas[0] * 1.5f};
  return m;
}

io::Json flowJson(const FlowParams& p) {
  io::Json j = stageParamsJson("optical_flow", p);
  j["motion"] = {io::jsonFloat(kValidationMotionX), io::jsonFloat(kValidationMotionY)};
  return j;
}

}  // namespace

FrangiDifference frangiDifference(const SegmentationResult& ref, const SegmentationResult& got) {
  FrangiDifference d;
  const double vmax = maxAbsOf(ref.vesselness);
  d.vesselness = relative(maxAbsDiffOf(ref.vesselness, got.vesselness), vmax);
  int strong = 0, mismatched = 0;
  for (int y = 0; y < ref.vesselness.height(); ++y) {
    for (int x = 0; x < ref.vesselness.width(); ++x) {
      if (ref.vesselness.at(x, y) <= tolerance::kFrangiStrongFraction * vmax) continue;
      ++strong;
      d.directionDeg =
          std::max(d.directionDeg, orientationErrorDeg(ref.direction.at(x, y, 0), ref.direction.at(x, y, 1),
                                                       got.direction.at(x, y, 0), got.direction.at(x, y, 1)));
      if (ref.scale.at(x, y) != got.scale.at(x, y)) ++mismatched;
    }
  }
  d.scaleMismatch = strong > 0 ? static_cast<double>(mismatched) / strong : 0.0;
  return d;
}

double meanEndpointDifference(const Image& a, const Image& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.pixelCount(); ++i)
    s += std::hypot(a.data()[2 * i] - b.data()[2 * i], a.data()[2 * i + 1] - b.data()[2 * i + 1]);
  return a.pixelCount() > 0 ? s / static_cast<double>(a.pixelCount()) : 0.0;
}

double blurDifference(const Image& ref, const Image& got, double outlierFraction) {
  require(ref.channels() == 2 && got.channels() == 2 && ref.pixelCount() == got.pixelCount(),
          ErrorCode::Internal, "validate", "blurred fields of different shapes");
  return largestBut(blurDifferences(ref, got), outlierFraction);
}

struct BackendValidator::Outputs {
  SegmentationResult single, multi;
  std::vector<SegmentationResult> blurred;  // one per params.blurModes
  Image flow;
  Image remapped;
  std::map<std::string, Image> project, deproject, reproject;
};

namespace {

BackendValidator::Outputs runAll(Backend& backend, const ValidationInputs& in, const ValidationParams& p) {
  BackendValidator::Outputs out;
  out.single = segment(backend, in.image, singleScale(p.frangi));
  out.multi = segment(backend, in.image, multiScale(p.frangi));
  for (BlurMode mode : p.blurModes)
    out.blurred.push_back(segment(backend, in.image, multiScale(p.frangi), BlurParams{p.blurSigma, mode}));
  out.flow = estimateFlow(backend, in.image, in.moved, p.flow);
  out.remapped = runStageOnce(backend, makeRemapStage(RemapParams{}),
                              {{"image", in.image}, {"map", in.remapMap}}, {"remapped"})
                     .at("remapped");
  std::map<std::string, Image> samples = in.curveSamples;
  samples.erase("left_displacement");
  samples.erase("right_displacement");
  out.project = runStageOnce(backend, makeProjectStage(in.projection), samples, kProjectPorts);
  out.deproject = runStageOnce(backend, makeDeprojectStage(in.projection), in.curveSamples, kDeprojectPorts);
  out.reproject = runStageOnce(backend, makeReprojectStage(in.reprojection), {{"disparity", in.disparity}},
                               kReprojectPorts);
  return out;
}

}  // namespace

ValidationInputs validationInputs(const Image& grey, const std::string& source) {
  require(!grey.empty() && grey.channels() == 1, ErrorCode::InvalidImage, source,
          "validation needs a grey image");
  const int w = grey.width(), h = grey.height();
  ValidationInputs in;
  in.source = source;
  in.image = grey;
  in.moved = shifted(grey, kValidationMotionX, kValidationMotionY);
  in.remapMap = benchRemapMap(w, h);
  SyntheticBenchInputs synthetic;
  in.curveSamples = synthetic.curveSamples(w, h);
  // Displacements of a few pixels, as a tracker measures them.
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1.5f, 1.5f);
  Image dl(w, h, 2), dr(w, h, 2);
  for (std::size_t i = 0; i < 2 * grey.pixelCount(); ++i) {
    dl.data()[i] = u(rng);
    dr.data()[i] = u(rng);
  }
  in.curveSamples["left_displacement"] = dl;
  in.curveSamples["right_displacement"] = dr;
  in.projection = synthetic.projection();
  in.disparity = benchDisparity(w, h);
  for (std::size_t i = 0; i < in.disparity.pixelCount(); i += 13) in.disparity.data()[i] = -1.0f;
  in.reprojection = synthetic.reprojection();
  return in;
}

ValidationInputs syntheticValidationInputs(int width, int height) {
  SyntheticBenchInputs synthetic;
  return validationInputs(synthetic.scene(width, height), "synthetic suture scene");
}

io::Json ValidationRecord::toJson() const {
  io::Json j;
  j["stage"] = stage;
  j["metric"] = metric;
  j["measured"] = measured;
  j["tolerance"] = tolerance;
  j["unit"] = unit;
  j["pass"] = pass;
  j["params"] = params;
  return j;
}

bool BackendValidation::pass() const {
  return !skipped &&
         std::all_of(records.begin(), records.end(), [](const ValidationRecord& r) { return r.pass; });
}

io::Json deviceJson(const DeviceInfo& d) {
  return {{"backend", toString(d.backend)},
          {"index", d.index},
          {"name", d.name},
          {"type", toString(d.type)},
          {"driver", d.driver},
          {"api", d.api},
          {"subgroup_size", d.subgroupSize},
          {"fp16", d.fp16},
          {"fp64", d.fp64},
          {"float_atomics", d.floatAtomics},
          {"global_memory_mib", static_cast<double>(d.globalMemoryBytes) / (1024.0 * 1024.0)},
          {"max_workgroup_invocations", d.maxWorkgroupInvocations},
          {"shared_memory_bytes", d.sharedMemoryBytes},
          {"compute_units", d.computeUnits}};
}

io::Json BackendValidation::toJson() const {
  io::Json j;
  j["backend"] = toString(backend);
  if (skipped) {
    j["skipped"] = true;
    j["reason"] = reason;
    return j;
  }
  j["device"] = deviceJson(device);
  io::Json list = io::Json::array();
  for (const auto& r : records) list.push_back(r.toJson());
  j["records"] = std::move(list);
  j["pass"] = pass();
  return j;
}

std::string BackendValidation::table() const {
  if (skipped) return std::string(toString(backend)) + ": skipped (" + reason + ")\n";
  char line[512];
  std::snprintf(line, sizeof line,
                "%s: %s [%s]\n  driver %s | api %s | subgroup %u, fp16 %s, fp64 %s, float atomics %s\n",
                toString(backend), device.name.c_str(), toString(device.type), device.driver.c_str(),
                device.api.c_str(), device.subgroupSize, device.fp16 ? "yes" : "no",
                device.fp64 ? "yes" : "no", device.floatAtomics ? "yes" : "no");
  std::string out = line;
  std::snprintf(line, sizeof line, "  %-14s %-11s %-9s %-9s %-6s %s\n", "stage", "metric", "measured",
                "tolerance", "result", "unit");
  out += line;
  int passed = 0;
  for (const auto& r : records) {
    std::snprintf(line, sizeof line, "  %-14s %-11s %-9s %-9s %-6s %s\n", r.stage.c_str(), r.metric.c_str(),
                  formatNumber(r.measured).c_str(), formatNumber(r.tolerance).c_str(),
                  r.pass ? "pass" : "FAIL", r.unit.c_str());
    out += line;
    passed += r.pass ? 1 : 0;
  }
  std::snprintf(line, sizeof line, "  %s: %s (%d of %zu pass)\n", toString(backend), pass() ? "pass" : "FAIL",
                passed, records.size());
  return out + line;
}

BackendValidator::BackendValidator(ValidationInputs inputs, ValidationParams params)
    : inputs_(std::move(inputs)), params_(std::move(params)) {
  const int w = inputs_.image.width(), h = inputs_.image.height();
  require(params_.toleranceScale > 0 && std::isfinite(params_.toleranceScale), ErrorCode::InvalidArgument,
          "--tolerance-scale", "must be positive and finite");
  require(!params_.frangi.sigmas.empty(), ErrorCode::InvalidArgument, "frangi", "needs at least one sigma");
  singleScale(params_.frangi).validate(w, h);
  multiScale(params_.frangi).validate(w, h);
  for (BlurMode mode : params_.blurModes) BlurParams{params_.blurSigma, mode}.validate(w, h);
  params_.flow.validate(w, h);
  auto cpu = createBackend({"cpu", "", false});
  reference_ = std::make_unique<Outputs>(runAll(*cpu, inputs_, params_));
}

BackendValidator::~BackendValidator() = default;

BackendValidation BackendValidator::validate(Backend& backend) const {
  BackendValidation v;
  v.backend = backend.kind();
  v.device = backend.info();
  const Outputs got = runAll(backend, inputs_, params_);
  const Outputs& ref = *reference_;
  const io::Json where = {{"backend", toString(backend.kind())}, {"device", backend.info().name}};
  const auto add = [&](const std::string& stage, const std::string& metric, const std::string& unit,
                       double measured, double tolerance, io::Json params) {
    ValidationRecord r;
    r.stage = stage;
    r.metric = metric;
    r.unit = unit;
    r.measured = measured;
    r.tolerance = tolerance * params_.toleranceScale;
    // NaN compares false: a non-finite difference fails.
    r.pass = measured <= r.tolerance;
    r.params = where;
    r.params.update(params);
    r.params["input"] = inputs_.source;
    r.params["width"] = inputs_.image.width();
    r.params["height"] = inputs_.image.height();
    v.records.push_back(std::move(r));
  };
  const auto addFrangi = [&](const std::string& stage, const SegmentationResult& a,
                             const SegmentationResult& b, const FrangiParams& p) {
    const FrangiDifference d = frangiDifference(a, b);
    const io::Json params = segmentationParamsJson(p, std::nullopt);
    add(stage, "vesselness", "max|diff| / max|V_cpu|", d.vesselness, tolerance::kFrangiVesselness, params);
    add(stage, "direction", "max angle, degrees, where V_cpu > 1% of max", d.directionDeg,
        tolerance::kFrangiDirectionDeg, params);
    add(stage, "scale", "fraction of those pixels with another scale index", d.scaleMismatch,
        tolerance::kFrangiScaleMismatch, params);
  };
  addFrangi("frangi_single", ref.single, got.single, singleScale(params_.frangi));
  addFrangi("frangi_multi", ref.multi, got.multi, multiScale(params_.frangi));
  for (std::size_t i = 0; i < params_.blurModes.size(); ++i) {
    const BlurMode mode = params_.blurModes[i];
    const std::string stage = std::string("blur_") + modeName(mode);
    const io::Json params =
        segmentationParamsJson(multiScale(params_.frangi), BlurParams{params_.blurSigma, mode});
    const Image& a = ref.blurred[i].blurred;
    const Image& b = got.blurred[i].blurred;
    // A rounding flip of the sign mode's test moves a pixel by far more than
    // a rounding, so its worst 0.01 % are set aside; the tensor mode's
    // differences are bounded, so every pixel counts.
    if (mode == BlurMode::Sign) {
      add(stage, "blurred", "max min(|b-b_cpu|, |b+b_cpu|) / max|b_cpu|, worst 0.01% of pixels aside",
          blurDifference(a, b, tolerance::kBlurSignOutlierFraction), tolerance::kBlurSign, params);
    } else {
      add(stage, "blurred", "max min(|b-b_cpu|, |b+b_cpu|) / max|b_cpu|", blurDifference(a, b, 0.0),
          tolerance::kBlurTensor, params);
    }
  }
  add("flow", "endpoint", "mean |flow - flow_cpu|, px", meanEndpointDifference(ref.flow, got.flow),
      tolerance::kFlowMeanEndpointPx, flowJson(params_.flow));
  add("remap", "remapped", "max|diff| / max(1, max|r_cpu|)",
      maxAbsDiffOf(ref.remapped, got.remapped) / std::max(1.0, maxAbsOf(ref.remapped)), tolerance::kRemap,
      {{"map", "left rectification of the bench rig"}, {"border", "constant"}, {"channels", 1}});
  const io::Json rig = {{"rig", "bench rig 640x480"},
                        {"samples", inputs_.curveSamples.at("points").pixelCount()}};
  add("project", "ports", "worst port: max|diff| / max(1, max|o_cpu|)",
      worstPort(ref.project, got.project, kProjectPorts), tolerance::kProject, rig);
  add("deproject", "ports", "worst port: max|diff| / max(1, max|o_cpu|)",
      worstPort(ref.deproject, got.deproject, kDeprojectPorts), tolerance::kDeproject, rig);
  const io::Json q = {{"rig", "bench rig 640x480"},
                      {"min_disparity", io::jsonFloat(inputs_.reprojection.minDisparity)}};
  add("reproject", "xyz", "max|diff| / max|xyz_cpu|",
      relative(maxAbsDiffOf(ref.reproject.at("xyz"), got.reproject.at("xyz")),
               maxAbsOf(ref.reproject.at("xyz"))),
      tolerance::kReproject, q);
  add("reproject", "valid", "pixels whose validity flag differs",
      differingValues(ref.reproject.at("xyz_valid"), got.reproject.at("xyz_valid")), 0.0, q);
  return v;
}

std::map<std::string, Image> runStageOnce(Backend& backend, std::unique_ptr<Stage> stage,
                                          const std::map<std::string, Image>& inputs,
                                          const std::vector<std::string>& readback) {
  PipelineOptions opt;
  opt.inputs.clear();
  for (const auto& [name, img] : inputs) opt.inputs.push_back({name, img.channels()});
  opt.framesInFlight = 1;
  opt.warmupFrames = 0;
  opt.readback = readback;
  const Image& first = inputs.begin()->second;
  Pipeline p(backend, first.width(), first.height(), opt);
  p.add(std::move(stage));
  return p.wait(p.submit(inputs)).outputs;
}

}  // namespace strand::eval
