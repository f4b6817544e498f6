#include "strand/pipeline.hpp"

#include <algorithm>
#include <chrono>

#include "strand/error.hpp"

namespace strand {

struct Pipeline::Slot {
  std::unique_ptr<CommandList> commands;
  std::map<std::string, DeviceImage> ports;
  std::vector<std::map<std::string, Buffer>> scratch;  // one map per stage
  std::map<std::string, Image> host;                   // readback targets
  bool busy = false;
  std::uint64_t frame = 0;
  std::chrono::steady_clock::time_point submitted;
};

Pipeline::Pipeline(Backend& backend, int width, int height, PipelineOptions options)
    : backend_(backend), width_(width), height_(height), options_(std::move(options)) {
  require(width > 0 && height > 0, ErrorCode::InvalidArgument, "pipeline",
          "frame size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  require(options_.framesInFlight >= 1 && options_.framesInFlight <= 8, ErrorCode::InvalidArgument,
          "pipeline", "framesInFlight must be 1..8, got " + std::to_string(options_.framesInFlight));
  require(options_.warmupFrames >= 0, ErrorCode::InvalidArgument, "pipeline", "warmupFrames must be >= 0");
}

Pipeline::~Pipeline() {
  // Device work must finish before the buffers it uses are freed.
  for (auto& s : slots_) {
    if (s->busy) {
      try {
        s->commands->wait();
      } catch (...) {  // destructor: nothing useful to do with a late error
      }
    }
  }
}

Pipeline& Pipeline::add(std::unique_ptr<Stage> stage) {
  require(!finalized_, ErrorCode::InvalidArgument, "pipeline", "stages must be added before the first frame");
  require(stage != nullptr, ErrorCode::InvalidArgument, "pipeline", "null stage");
  stage->validate(width_, height_);
  stages_.push_back(std::move(stage));
  return *this;
}

void Pipeline::finalize() {
  require(!stages_.empty(), ErrorCode::InvalidArgument, "pipeline", "no stages");
  require(!options_.inputs.empty(), ErrorCode::InvalidArgument, "pipeline", "no input ports");
  portChannels_.clear();
  for (const auto& in : options_.inputs) {
    require(in.channels >= 1 && in.channels <= 4, ErrorCode::InvalidArgument, "pipeline",
            "input '" + in.name + "' must have 1..4 channels");
    require(portChannels_.emplace(in.name, in.channels).second, ErrorCode::InvalidArgument, "pipeline",
            "input '" + in.name + "' is declared twice");
  }
  for (const auto& st : stages_) {
    const StageSpec spec = st->setup();
    for (const auto& in : spec.inputs) {
      auto it = portChannels_.find(in.name);
      require(it != portChannels_.end(), ErrorCode::InvalidArgument, st->name(),
              "input '" + in.name + "' is produced by no earlier stage");
      require(it->second == in.channels, ErrorCode::InvalidArgument, st->name(),
              "input '" + in.name + "' has " + std::to_string(it->second) + " channels, stage expects " +
                  std::to_string(in.channels));
    }
    for (const auto& out : spec.outputs) {
      require(!portChannels_.count(out.name), ErrorCode::InvalidArgument, st->name(),
              "output '" + out.name + "' is already produced by an earlier stage");
      portChannels_[out.name] = out.channels;
    }
  }
  for (const auto& name : options_.readback) {
    require(portChannels_.count(name) > 0, ErrorCode::InvalidArgument, "pipeline",
            "readback port '" + name + "' does not exist");
  }
  const std::size_t px = static_cast<std::size_t>(width_) * height_;
  for (int i = 0; i < options_.framesInFlight; ++i) {
    auto slot = std::make_unique<Slot>();
    slot->commands = backend_.createCommandList();
    for (const auto& [name, ch] : portChannels_) {
      slot->ports[name] = DeviceImage{backend_.createBuffer(px * ch * sizeof(float)), width_, height_, ch};
    }
    slot->scratch.resize(stages_.size());
    slots_.push_back(std::move(slot));
  }
  stageMs_.assign(stages_.size(), {});
  finalized_ = true;
}

std::uint64_t Pipeline::submit(const Image& frame) {
  require(options_.inputs.size() == 1, ErrorCode::InvalidArgument, "pipeline",
          "this pipeline has several inputs: submit one image per input port");
  return submit(std::map<std::string, Image>{{options_.inputs[0].name, frame}});
}

std::uint64_t Pipeline::submit(const ImageView& frame) {
  require(options_.inputs.size() == 1, ErrorCode::InvalidArgument, "pipeline",
          "this pipeline has several inputs: submit one image per input port");
  require(options_.inputs[0].channels == 1, ErrorCode::InvalidArgument, "pipeline",
          "an image view feeds a 1-channel input; '" + options_.inputs[0].name + "' has " +
              std::to_string(options_.inputs[0].channels));
  return submit(toGreyImage(frame, "pipeline input '" + options_.inputs[0].name + "'"));
}

std::uint64_t Pipeline::submit(const std::map<std::string, Image>& inputs) {
  require(inputs.size() == options_.inputs.size(), ErrorCode::InvalidArgument, "pipeline",
          "expected " + std::to_string(options_.inputs.size()) + " input image(s), got " +
              std::to_string(inputs.size()));
  for (const auto& spec : options_.inputs) {
    auto it = inputs.find(spec.name);
    require(it != inputs.end(), ErrorCode::InvalidArgument, "pipeline",
            "no image for input '" + spec.name + "'");
    const Image& frame = it->second;
    const std::string what = "pipeline input '" + spec.name + "'";
    validateImage(frame, spec.channels, what);
    require(frame.width() == width_ && frame.height() == height_, ErrorCode::InvalidImage, what,
            "frame is " + std::to_string(frame.width()) + "x" + std::to_string(frame.height()) +
                ", pipeline expects " + std::to_string(width_) + "x" + std::to_string(height_));
  }
  if (!finalized_) finalize();
  const std::uint64_t id = next_;
  Slot& slot = *slots_[id % slots_.size()];
  if (slot.busy) collect(slot);
  CommandList& cmd = *slot.commands;
  cmd.reset();
  for (const auto& [name, frame] : inputs)
    cmd.upload(slot.ports.at(name).buffer, frame.data(), frame.bytes());
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    StageContext ctx(backend_, cmd, width_, height_, slot.ports, slot.scratch[i], stages_[i]->name());
    cmd.beginTimer(stages_[i]->name());
    stages_[i]->compute(ctx);
    cmd.endTimer();
  }
  for (const auto& name : options_.readback) {
    const DeviceImage& d = slot.ports.at(name);
    Image& host = slot.host[name];
    if (host.empty()) host = Image(width_, height_, d.channels);
    cmd.download(d.buffer, host.data(), host.bytes());
  }
  slot.frame = id;
  slot.submitted = std::chrono::steady_clock::now();
  cmd.submit();
  slot.busy = true;
  ++next_;
  return id;
}

void Pipeline::collect(Slot& slot) {
  slot.busy = false;  // even when wait() throws, the slot is free again
  slot.commands->wait();
  FrameResult r;
  r.frame = slot.frame;
  r.latencyMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - slot.submitted).count();
  r.stageTimes = slot.commands->timings();
  for (auto& [name, img] : slot.host) r.outputs[name] = std::move(img);
  slot.host.clear();
  if (r.frame >= static_cast<std::uint64_t>(options_.warmupFrames)) {
    latencyMs_.push_back(r.latencyMs);
    for (std::size_t i = 0; i < r.stageTimes.size() && i < stageMs_.size(); ++i) {
      stageMs_[i].push_back(r.stageTimes[i].ms);
    }
  }
  done_[r.frame] = std::move(r);
}

Pipeline::Slot& Pipeline::slotFor(std::uint64_t id) {
  for (auto& s : slots_) {
    if (s->busy && s->frame == id) return *s;
  }
  throw Error(ErrorCode::InvalidArgument, "pipeline",
              "frame " + std::to_string(id) + " was never submitted or was already collected");
}

bool Pipeline::ready(std::uint64_t id) {
  if (done_.count(id)) return true;
  return slotFor(id).commands->ready();
}

FrameResult Pipeline::wait(std::uint64_t id) {
  if (!done_.count(id)) collect(slotFor(id));
  auto node = done_.extract(id);
  return std::move(node.mapped());
}

namespace {
LatencyStats summarize(std::string path, std::vector<double> v) {
  LatencyStats s;
  s.path = std::move(path);
  s.frames = static_cast<int>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.medianMs = v[v.size() / 2];
  s.p90Ms = v[std::min(v.size() - 1, static_cast<std::size_t>(0.9 * static_cast<double>(v.size())))];
  s.maxMs = v.back();
  return s;
}
}  // namespace

std::vector<LatencyStats> Pipeline::latency() const {
  std::vector<LatencyStats> out;
  for (const auto& port : options_.readback)
    out.push_back(summarize(options_.inputs[0].name + " -> " + port, latencyMs_));
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    out.push_back(summarize("stage " + stages_[i]->name() + " (device)", stageMs_[i]));
  }
  return out;
}

}  // namespace strand
