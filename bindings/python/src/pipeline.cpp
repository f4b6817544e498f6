// strand.Pipeline: stages over frames of one size with frames in flight.
// submit() uploads a frame and returns at once unless every slot is busy;
// wait(id) hands back that frame's read-back ports as arrays (owning the
// engine's images) with the stage timings. The GIL is released while the
// engine converts, uploads or waits, so other Python threads (a capture
// loop) keep running.
#include <pybind11/stl.h>

#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "device.hpp"
#include "params.hpp"
#include "strand/error.hpp"
#include "strand/pipeline.hpp"
#include "strand/stage_registry.hpp"
#include "strand/stages.hpp"
#include "timings.hpp"

namespace py = pybind11;

namespace strand::python {
namespace {

// A stage from a registry name ("frangi", "directional_blur", ...) with its
// defaults, or from a FrangiParams / BlurParams / FlowParams.
std::unique_ptr<Stage> stageOf(const py::handle& item, std::size_t index) {
  if (py::isinstance<py::str>(item)) return makeStage(item.cast<std::string>());
  if (py::isinstance<FrangiParams>(item)) return makeFrangiStage(item.cast<FrangiParams>());
  if (py::isinstance<BlurParams>(item)) return makeDirectionalBlurStage(item.cast<BlurParams>());
  if (py::isinstance<FlowParams>(item)) return makeOpticalFlowStage(item.cast<FlowParams>());
  throw Error(ErrorCode::InvalidArgument, "stages[" + std::to_string(index) + "]",
              "expected a stage name or a FrangiParams, BlurParams or FlowParams, got " +
                  py::str(py::type::of(item).attr("__name__")).cast<std::string>());
}

class PyPipeline {
 public:
  PyPipeline(Device& device, int width, int height, const py::sequence& stageList,
             std::vector<std::string> readback, int framesInFlight, int warmupFrames) {
    require(py::len(stageList) > 0, ErrorCode::InvalidArgument, "Pipeline", "stages is empty");
    std::vector<std::unique_ptr<Stage>> stages;
    for (std::size_t i = 0; i < py::len(stageList); ++i) {
      py::object item = stageList[i];
      stages.push_back(stageOf(item, i));
    }
    // The pipeline's inputs are the ports no earlier stage writes, in order
    // of first use ("image"; "previous" and "image" for the flow).
    std::set<std::string> written;
    PipelineOptions opt;
    opt.inputs.clear();
    for (const auto& stage : stages) {
      const StageSpec spec = stage->setup();
      for (const PortSpec& in : spec.inputs) {
        bool known = written.count(in.name) > 0;
        for (const PortSpec& p : opt.inputs) known = known || p.name == in.name;
        if (!known) opt.inputs.push_back(in);
      }
      for (const PortSpec& out : spec.outputs) written.insert(out.name);
    }
    // Default read-back: what the last stage writes.
    if (readback.empty())
      for (const PortSpec& out : stages.back()->setup().outputs) readback.push_back(out.name);
    for (const std::string& port : readback)
      require(written.count(port) > 0, ErrorCode::InvalidArgument, "Pipeline readback",
              "no stage writes '" + port + "'");
    opt.readback = readback;
    opt.framesInFlight = framesInFlight;
    opt.warmupFrames = warmupFrames;
    inputs_ = opt.inputs;
    readback_ = readback;
    py::gil_scoped_release release;
    pipeline_ = std::make_unique<Pipeline>(*device.backend, width, height, opt);
    for (auto& stage : stages) pipeline_->add(std::move(stage));
  }

  std::uint64_t submit(const py::object& frame, const std::string& layout) {
    if (py::isinstance<py::dict>(frame)) return submitPorts(frame.cast<py::dict>());
    require(inputs_.size() == 1, ErrorCode::InvalidArgument, "Pipeline.submit",
            "this pipeline has " + std::to_string(inputs_.size()) + " inputs (" + inputNames() +
                "): submit a dict of arrays");
    if (inputs_[0].channels != 1) {
      py::dict one;
      one[py::str(inputs_[0].name)] = frame;
      return submitPorts(one);
    }
    ArrayView view = viewOfArray(frame.cast<py::array>(), "Pipeline.submit frame", layout);
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    return pipeline_->submit(view.view);
  }

  py::dict wait(std::uint64_t id) {
    FrameResult r;
    {
      py::gil_scoped_release release;
      std::lock_guard lock(mutex_);
      r = pipeline_->wait(id);
    }
    py::dict outputs;
    for (auto& [port, image] : r.outputs) outputs[py::str(port)] = arrayOf(std::move(image));
    py::dict d;
    d["frame"] = r.frame;
    d["outputs"] = outputs;
    d["timings"] = timingsDict(r.stageTimes);
    d["latency_ms"] = r.latencyMs;
    return d;
  }

  bool ready(std::uint64_t id) {
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    return pipeline_->ready(id);
  }

  py::list latency() {
    std::vector<LatencyStats> stats;
    {
      std::lock_guard lock(mutex_);
      stats = pipeline_->latency();
    }
    py::list out;
    for (const LatencyStats& s : stats) {
      py::dict d;
      d["path"] = s.path;
      d["frames"] = s.frames;
      d["median_ms"] = s.medianMs;
      d["p90_ms"] = s.p90Ms;
      d["max_ms"] = s.maxMs;
      out.append(d);
    }
    return out;
  }

  std::vector<std::string> inputs() const {
    std::vector<std::string> names;
    for (const PortSpec& p : inputs_) names.push_back(p.name);
    return names;
  }
  const std::vector<std::string>& readback() const { return readback_; }
  int width() const { return pipeline_->width(); }
  int height() const { return pipeline_->height(); }

 private:
  std::string inputNames() const {
    std::string s;
    for (const PortSpec& p : inputs_) s += (s.empty() ? "" : ", ") + p.name;
    return s;
  }

  std::uint64_t submitPorts(const py::dict& frames) {
    std::map<std::string, Image> images;
    for (const auto& [key, value] : frames) {
      const std::string port = py::str(key).cast<std::string>();
      const PortSpec* spec = nullptr;
      for (const PortSpec& p : inputs_)
        if (p.name == port) spec = &p;
      require(spec != nullptr, ErrorCode::InvalidArgument, "Pipeline.submit",
              "'" + port + "' is not an input of this pipeline (" + inputNames() + ")");
      images[port] = imageOfArray(value.cast<py::array>(), spec->channels, "Pipeline.submit '" + port + "'");
    }
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    return pipeline_->submit(images);
  }

  std::vector<PortSpec> inputs_;
  std::vector<std::string> readback_;
  std::unique_ptr<Pipeline> pipeline_;
  // The engine's Pipeline is used from one thread at a time; with the GIL
  // released, this keeps two Python threads from entering it together.
  std::mutex mutex_;
};

}  // namespace

void bindPipeline(py::module_& m) {
  py::class_<PyPipeline>(
      m, "Pipeline",
      "Stages over frames of one size, with frames in flight: submit() returns a frame id at "
      "once (it blocks only when every slot is busy), wait(id) returns that frame's results.")
      .def(
          py::init<Device&, int, int, const py::sequence&, std::vector<std::string>, int, int>(),
          py::arg("device"), py::arg("width"), py::arg("height"), py::kw_only(), py::arg("stages"),
          py::arg("readback") = std::vector<std::string>{},
          py::arg("frames_in_flight") = PipelineOptions{}.framesInFlight,
          py::arg("warmup_frames") = PipelineOptions{}.warmupFrames,
          py::keep_alive<1, 2>(),  // the device outlives the pipeline
          "stages: names ('frangi', 'directional_blur', 'optical_flow', ...) or FrangiParams / BlurParams /\n"
          "FlowParams, in order; readback: the ports to return (default: the last stage's outputs);\n"
          "warmup_frames: left out of latency().")
      .def("submit", &PyPipeline::submit, py::arg("frame"), py::kw_only(), py::arg("layout") = "",
           "Submits one frame (an array for a single input, or a dict {input: array}); returns its id.")
      .def("wait", &PyPipeline::wait, py::arg("id"),
           "Waits for frame id: {'frame': id, 'outputs': {port: array}, 'timings': {stage: ms},\n"
           "'latency_ms': submit to ready, wall clock}. Each id is returned once.")
      .def("ready", &PyPipeline::ready, py::arg("id"))
      .def("latency", &PyPipeline::latency,
           "End-to-end latency per read-back path and device time per stage, warm-up frames left out:\n"
           "[{'path', 'frames', 'median_ms', 'p90_ms', 'max_ms'}].")
      .def_property_readonly("inputs", &PyPipeline::inputs)
      .def_property_readonly("readback", &PyPipeline::readback)
      .def_property_readonly("width", &PyPipeline::width)
      .def_property_readonly("height", &PyPipeline::height);
}

}  // namespace strand::python
