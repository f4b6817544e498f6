#include "strand/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "strand/error.hpp"

namespace strand {

namespace {

// Latency statistics cover the last 8192 to 16384 frames: a pipeline that runs
// for days must not grow by a sample per frame (strand_soak saw its RSS creep
// by about 80 bytes a frame). Trimming in halves keeps push O(1) amortised.
constexpr std::size_t kLatencyWindow = 8192;

void keepRecent(std::vector<double>& samples, double value) {
  if (samples.size() >= 2 * kLatencyWindow)
    samples.erase(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(kLatencyWindow));
  samples.push_back(value);
}

}  // namespace

struct Pipeline::Slot {
  std::unique_ptr<CommandList> commands;
  std::map<std::string, DeviceImage> ports;
  std::vector<std::map<std::string, Buffer>> scratch;  // one map per stage
  std::map<std::string, Image> host;                   // readback targets
  std::map<std::string, Buffer> ownInputs;  // the input ports' own buffers (a frame may lend its own)
  // Buffers of each device-output port; one is free when only the pool holds it.
  std::map<std::string, std::vector<Buffer>> outputPool;
  Buffer raw;  // the host rows of submit(ImageView), as uploaded
  std::map<std::string, Buffer> convertScratch;
  bool converted = false;  // this frame ran convert (its first timer)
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
  for (const auto& name : options_.deviceOutputs) {
    require(portChannels_.count(name) > 0, ErrorCode::InvalidArgument, "pipeline",
            "device output port '" + name + "' does not exist");
    for (const auto& in : options_.inputs) {
      require(in.name != name, ErrorCode::InvalidArgument, "pipeline",
              "device output port '" + name + "' is a pipeline input");
    }
  }
  const std::size_t px = static_cast<std::size_t>(width_) * height_;
  for (int i = 0; i < options_.framesInFlight; ++i) {
    auto slot = std::make_unique<Slot>();
    slot->commands = backend_.createCommandList();
    for (const auto& [name, ch] : portChannels_) {
      slot->ports[name] = DeviceImage{backend_.createBuffer(px * ch * sizeof(float)), width_, height_, ch};
    }
    for (const auto& in : options_.inputs) slot->ownInputs[in.name] = slot->ports.at(in.name).buffer;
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

void Pipeline::requireSingleInput(int channels, const char* kind) const {
  require(options_.inputs.size() == 1, ErrorCode::InvalidArgument, "pipeline",
          "this pipeline has several inputs: submit one image per input port");
  if (channels > 0) {
    require(options_.inputs[0].channels == channels, ErrorCode::InvalidArgument, "pipeline",
            std::string(kind) + " feeds a " + std::to_string(channels) + "-channel input; '" +
                options_.inputs[0].name + "' has " + std::to_string(options_.inputs[0].channels));
  }
}

namespace {

// toGreyImage() rejects non-finite float samples; the device conversion keeps
// that behaviour for host views with one pass over the samples it reads.
void requireFiniteSamples(const ImageView& view, const std::string& what) {
  const int ch = channelsOf(view.layout);
  const int used = ch == 4 ? 3 : ch;
  const auto* base = static_cast<const unsigned char*>(view.data);
  for (int y = 0; y < view.height; ++y) {
    const unsigned char* row = base + static_cast<std::size_t>(y) * view.stride();
    for (int x = 0; x < view.width; ++x) {
      for (int c = 0; c < used; ++c) {
        float v;
        std::memcpy(&v, row + (static_cast<std::size_t>(x) * ch + c) * sizeof(float), sizeof(float));
        if (!std::isfinite(v)) {
          throw Error(ErrorCode::InvalidImage, what,
                      "non-finite value at pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")");
        }
      }
    }
  }
}

void requireFrameSize(int width, int height, int expectedWidth, int expectedHeight, const std::string& what) {
  require(width == expectedWidth && height == expectedHeight, ErrorCode::InvalidImage, what,
          "frame is " + std::to_string(width) + "x" + std::to_string(height) + ", pipeline expects " +
              std::to_string(expectedWidth) + "x" + std::to_string(expectedHeight));
}

void requireDeviceBuffer(const Backend& backend, const Buffer& buffer, std::size_t bytes,
                         const std::string& what) {
  require(static_cast<bool>(buffer), ErrorCode::InvalidArgument, what, "the buffer is empty");
  require(backend.owns(buffer), ErrorCode::InvalidArgument, what,
          std::string("the buffer belongs to another backend, not this pipeline's ") +
              toString(backend.kind()) + " device '" + backend.info().name + "'");
  require(buffer.bytes() >= bytes, ErrorCode::InvalidArgument, what,
          "the buffer holds " + std::to_string(buffer.bytes()) + " bytes, the frame needs " +
              std::to_string(bytes));
}

}  // namespace

std::uint64_t Pipeline::submit(const ImageView& frame) {
  requireSingleInput(1, "an image view");
  const std::string what = "pipeline input '" + options_.inputs[0].name + "'";
  validateImageView(frame, what);
  requireFrameSize(frame.width, frame.height, width_, height_, what);
  if (frame.type == PixelType::F32) requireFiniteSamples(frame, what);
  const ConvertParams params = convertParamsOf(frame);
  params.validate(width_, height_);
  // The rows as they lie in memory, stride included, up to a whole word.
  const std::size_t rawBytes = params.rawBytes(width_, height_);
  const std::size_t span = static_cast<std::size_t>(height_ - 1) * frame.stride() + frame.rowBytes();
  const void* src = frame.data;
  if (span != rawBytes) {  // never read past the caller's last byte
    padded_.assign(rawBytes, 0);
    std::memcpy(padded_.data(), frame.data, span);
    src = padded_.data();
  }
  Slot& slot = beginFrame();
  if (!slot.raw || slot.raw.bytes() < rawBytes) slot.raw = backend_.createBuffer(rawBytes);
  slot.commands->upload(slot.raw, src, rawBytes);
  recordConvert(slot, slot.raw, params);
  return recordAndSubmit(slot);
}

std::uint64_t Pipeline::submit(const DeviceImage& frame) {
  requireSingleInput(0, "");
  const PortSpec& in = options_.inputs[0];
  const std::string what = "pipeline input '" + in.name + "'";
  requireFrameSize(frame.width, frame.height, width_, height_, what);
  require(frame.channels == in.channels, ErrorCode::InvalidImage, what,
          "device frame has " + std::to_string(frame.channels) + " channels, the input has " +
              std::to_string(in.channels));
  requireDeviceBuffer(backend_, frame.buffer,
                      static_cast<std::size_t>(width_) * height_ * in.channels * sizeof(float), what);
  Slot& slot = beginFrame();
  slot.ports.at(in.name).buffer = frame.buffer;  // lent for this frame; beginFrame() restores
  return recordAndSubmit(slot);
}

std::uint64_t Pipeline::submit(const DeviceFrameView& frame) {
  requireSingleInput(1, "a device frame view");
  const std::string what = "pipeline input '" + options_.inputs[0].name + "'";
  requireFrameSize(frame.width, frame.height, width_, height_, what);
  ConvertParams params;
  params.type = frame.type;
  params.layout = frame.layout;
  params.strideBytes = frame.strideBytes;
  params.validate(width_, height_);
  requireDeviceBuffer(backend_, frame.buffer, params.rawBytes(width_, height_), what);
  Slot& slot = beginFrame();
  recordConvert(slot, frame.buffer, params);
  return recordAndSubmit(slot);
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
    requireFrameSize(frame.width(), frame.height(), width_, height_, what);
  }
  Slot& slot = beginFrame();
  for (const auto& [name, frame] : inputs)
    slot.commands->upload(slot.ports.at(name).buffer, frame.data(), frame.bytes());
  return recordAndSubmit(slot);
}

Pipeline::Slot& Pipeline::beginFrame() {
  if (!finalized_) finalize();
  Slot& slot = *slots_[next_ % slots_.size()];
  if (slot.busy) collect(slot);
  slot.commands->reset();  // drops the list's references to last frame's buffers
  for (const auto& [name, own] : slot.ownInputs) slot.ports.at(name).buffer = own;
  // Each device output gets a buffer no caller holds any more (or a new one).
  for (const auto& name : options_.deviceOutputs) {
    DeviceImage& port = slot.ports.at(name);
    port.buffer = Buffer();
    std::vector<Buffer>& pool = slot.outputPool[name];
    auto freeOne = std::find_if(pool.begin(), pool.end(), [](const Buffer& b) { return b.useCount() == 1; });
    if (freeOne == pool.end()) {
      pool.push_back(
          backend_.createBuffer(static_cast<std::size_t>(width_) * height_ * port.channels * sizeof(float)));
      freeOne = std::prev(pool.end());
    }
    port.buffer = *freeOne;
  }
  slot.converted = false;
  return slot;
}

void Pipeline::recordConvert(Slot& slot, const Buffer& raw, const ConvertParams& params) {
  if (!convert_ || convertParams_.type != params.type || convertParams_.layout != params.layout ||
      convertParams_.stride(width_) != params.stride(width_)) {
    convert_ = makeConvertStage(params);
    convertParams_ = params;
  }
  // The stage's "raw" and "image" ports, bound to this frame's buffers.
  std::map<std::string, DeviceImage> ports{{"raw", DeviceImage{raw, width_, height_, 1}},
                                           {"image", slot.ports.at(options_.inputs[0].name)}};
  StageContext ctx(backend_, *slot.commands, width_, height_, ports, slot.convertScratch, "convert");
  slot.commands->beginTimer("convert");
  convert_->compute(ctx);
  slot.commands->endTimer();
  slot.converted = true;
}

std::uint64_t Pipeline::recordAndSubmit(Slot& slot) {
  const std::uint64_t id = next_;
  CommandList& cmd = *slot.commands;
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
  for (const auto& name : options_.deviceOutputs) r.deviceOutputs[name] = slot.ports.at(name);
  if (r.frame >= static_cast<std::uint64_t>(options_.warmupFrames)) {
    keepRecent(latencyMs_, r.latencyMs);
    const std::size_t first = slot.converted ? 1 : 0;  // convert is not one of stages_
    for (std::size_t i = 0; i + first < r.stageTimes.size() && i < stageMs_.size(); ++i) {
      keepRecent(stageMs_[i], r.stageTimes[i + first].ms);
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
