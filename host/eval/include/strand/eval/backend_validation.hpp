// Cross-backend validation: every stage on one backend against the cpu
// reference, each difference measured in its documented normalisation and
// checked against strand/eval/tolerances.hpp. `strand validate` prints it;
// docs/validation.md describes the stages, metrics and tolerances.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "strand/backend.hpp"
#include "strand/directional_blur.hpp"
#include "strand/frangi.hpp"
#include "strand/image.hpp"
#include "strand/io/json.hpp"
#include "strand/optical_flow.hpp"
#include "strand/projection.hpp"
#include "strand/reproject.hpp"
#include "strand/segmentation.hpp"

namespace strand::eval {

// What every stage runs on. The image drives Frangi, the blur, the flow (the
// image and a sub-pixel shift of it) and the remap; the geometric stages
// run on synthetic samples in front of the bench rig.
struct ValidationInputs {
  std::string source;                         // "synthetic suture scene" or the input file, for the report
  Image image;                                // grey, 1 channel
  Image moved;                                // image moved by kValidationMotion (bilinear, edges replicated)
  Image remapMap;                             // the left rectification map of a rig of the image's size
  std::map<std::string, Image> curveSamples;  // points, tangents, normals, binormals + displacements
  ProjectionParams projection;
  Image disparity;  // every 13th pixel missing (-1)
  ReprojectParams reprojection;
};

// The motion between image and moved, pixels.
inline constexpr float kValidationMotionX = 1.3f, kValidationMotionY = -0.7f;

// The inputs for a grey image; source names it in the report.
ValidationInputs validationInputs(const Image& grey, const std::string& source);
// The same for the benchmarks' synthetic suture scene at width x height.
ValidationInputs syntheticValidationInputs(int width, int height);

// The stage parameters. Frangi runs single-scale (frangi.sigmas if it has one
// sigma, else its middle one) and multi-scale (frangi.sigmas if it has
// several, else sigma / 1.5, sigma, sigma * 1.5); the blur runs after the
// multi-scale Frangi in each of blurModes.
struct ValidationParams {
  FrangiParams frangi;
  float blurSigma = 1.5f;
  std::vector<BlurMode> blurModes{BlurMode::Sign, BlurMode::Tensor};
  FlowParams flow;
  // Multiplies every tolerance: < 1 is stricter (a scale of 1e-9 fails
  // every stage whose difference is not exactly 0).
  double toleranceScale = 1.0;
};

// One measured difference.
struct ValidationRecord {
  std::string stage;   // frangi_single, frangi_multi, blur_sign, blur_tensor, flow, remap, ...
  std::string metric;  // vesselness, direction, scale, blurred, endpoint, ...
  std::string unit;    // the normalisation, e.g. "max|diff| / max|V_cpu|"
  double measured = 0;
  double tolerance = 0;  // after toleranceScale
  bool pass = false;
  io::Json params;  // what produced it: the stage parameters, backend and device
  io::Json toJson() const;
};

// One backend's validation, or why it was skipped.
struct BackendValidation {
  BackendKind backend = BackendKind::Cpu;
  bool skipped = false;
  std::string reason;  // why it was skipped
  DeviceInfo device;
  std::vector<ValidationRecord> records;
  bool pass() const;  // not skipped and every record passes
  io::Json toJson() const;
  // A table: stage, metric, measured, tolerance, pass/fail, unit.
  std::string table() const;
};

// The metrics, in the normalisations of strand/eval/tolerances.hpp; the
// cross-backend tests use them too.
struct FrangiDifference {
  double vesselness = 0;     // max |V - V_cpu| / max |V_cpu|
  double directionDeg = 0;   // max angle on the strong pixels (tolerance::kFrangiStrongFraction)
  double scaleMismatch = 0;  // fraction of the strong pixels with another scale index
};
FrangiDifference frangiDifference(const SegmentationResult& ref, const SegmentationResult& got);
// Per pixel min(|b - b_ref|, |b + b_ref|) / max |b_ref|; the largest once the
// worst outlierFraction of the pixels are set aside (0: every pixel).
double blurDifference(const Image& ref, const Image& got, double outlierFraction);
// Mean over pixels of |flow - flow_ref|, pixels.
double meanEndpointDifference(const Image& ref, const Image& got);

// One frame of one stage over `inputs` (all the same size, one port each),
// on a one-slot pipeline; returns the named read-back outputs.
std::map<std::string, Image> runStageOnce(Backend& backend, std::unique_ptr<Stage> stage,
                                          const std::map<std::string, Image>& inputs,
                                          const std::vector<std::string>& readback);

// The device as its driver reports it, for self-contained reports.
io::Json deviceJson(const DeviceInfo& device);

// Runs every stage on the cpu backend once at construction (the reference),
// then on each backend given to validate().
class BackendValidator {
 public:
  // Throws InvalidArgument when a parameter does not fit the input's size.
  BackendValidator(ValidationInputs inputs, ValidationParams params);
  ~BackendValidator();
  BackendValidator(const BackendValidator&) = delete;
  BackendValidator& operator=(const BackendValidator&) = delete;

  BackendValidation validate(Backend& backend) const;
  const ValidationInputs& inputs() const { return inputs_; }
  const ValidationParams& params() const { return params_; }

  struct Outputs;  // every stage's outputs on one backend

 private:
  ValidationInputs inputs_;
  ValidationParams params_;
  std::unique_ptr<Outputs> reference_;
};

}  // namespace strand::eval
