// A pipeline of stages over frames of one size. Each frame slot owns its
// device images, so with framesInFlight >= 2 frame t+1 computes while the
// caller consumes frame t. Only the ports the caller names are read back.
// A Pipeline is used by one thread at a time; several pipelines on several
// threads may share one Backend (docs/embedding.md, "Threading").
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "strand/backend.hpp"
#include "strand/convert.hpp"
#include "strand/device_frame_view.hpp"
#include "strand/image.hpp"
#include "strand/image_view.hpp"
#include "strand/stage.hpp"

namespace strand {

struct PipelineOptions {
  // Ports the caller uploads each frame, with their channel counts.
  std::vector<PortSpec> inputs{{"image", 1}};
  int framesInFlight = 2;
  int warmupFrames = 3;               // skipped by the latency statistics
  std::vector<std::string> readback;  // output ports to download
  // Output ports handed out as device buffers, without a download
  // (FrameResult::deviceOutputs). Each frame writes a buffer that no caller
  // holds: a DeviceImage from a FrameResult keeps its contents for as long
  // as the caller keeps a copy of it, and the pipeline recycles it only after
  // every copy is gone. Pipeline inputs cannot be listed.
  std::vector<std::string> deviceOutputs;
};

struct FrameResult {
  std::uint64_t frame = 0;
  std::map<std::string, Image> outputs;  // one per readback port
  // One per PipelineOptions::deviceOutputs port; the device work that wrote
  // them is complete when wait() returns.
  std::map<std::string, DeviceImage> deviceOutputs;
  // Device time of each stage, with "convert" first for a frame submitted
  // as an ImageView or DeviceFrameView.
  std::vector<Timing> stageTimes;
  double latencyMs = 0.0;  // submit() to results ready, wall clock
};

struct LatencyStats {
  std::string path;  // "image -> port", or a stage name
  int frames = 0;
  double medianMs = 0.0;
  double p90Ms = 0.0;
  double maxMs = 0.0;
};

class Pipeline {
 public:
  Pipeline(Backend& backend, int width, int height, PipelineOptions options = {});
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // Appends a stage; its inputs connect to the earlier output of the same
  // name, or to a pipeline input of that name.
  Pipeline& add(std::unique_ptr<Stage> stage);

  // Uploads the frame into the single input port and records every stage.
  // Returns the frame id. Blocks only when every slot is busy, until the
  // oldest one finishes.
  std::uint64_t submit(const Image& frame);
  // The same with one image per input port (e.g. "previous" and "image").
  std::uint64_t submit(const std::map<std::string, Image>& inputs);
  // A caller's frame (8/16-bit or float, grey or colour, any row stride) into
  // the single 1-channel input port, converted as toGreyImage() does. The
  // view is read before submit() returns, so the caller may reuse it at once.
  std::uint64_t submit(const ImageView& frame);
  // A frame already on the device, in the single input port's format
  // (width x height x channels floats), used in place without a copy: the
  // caller must not write it until wait(id) for this frame has returned.
  // InvalidArgument for a buffer of another backend or too small.
  std::uint64_t submit(const DeviceImage& frame);
  // Raw rows already on the device, converted there as submit(ImageView)
  // converts host rows (same results). Same lifetime rule as above; float
  // samples are not checked for non-finite values (they would need a
  // readback), NaN and infinity pass through to the stages.
  std::uint64_t submit(const DeviceFrameView& frame);
  // Blocks until frame id is done and returns its results (once).
  FrameResult wait(std::uint64_t id);
  bool ready(std::uint64_t id);

  // End-to-end latency (per readback path) and per-stage device time,
  // warm-up frames skipped.
  std::vector<LatencyStats> latency() const;

  Backend& backend() { return backend_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  struct Slot;
  void finalize();
  void requireSingleInput(int channels, const char* kind) const;
  Slot& beginFrame();
  void recordConvert(Slot& slot, const Buffer& raw, const ConvertParams& params);
  std::uint64_t recordAndSubmit(Slot& slot);
  void collect(Slot& slot);
  Slot& slotFor(std::uint64_t id);

  Backend& backend_;
  int width_;
  int height_;
  PipelineOptions options_;
  std::vector<std::unique_ptr<Stage>> stages_;
  std::unique_ptr<Stage> convert_;  // for the last raw frame's ConvertParams
  ConvertParams convertParams_;
  std::vector<unsigned char> padded_;  // host rows whose span is not whole words
  std::vector<std::unique_ptr<Slot>> slots_;
  std::map<std::string, int> portChannels_;
  std::map<std::uint64_t, FrameResult> done_;
  std::uint64_t next_ = 0;
  bool finalized_ = false;
  std::vector<std::vector<double>> stageMs_;
  std::vector<double> latencyMs_;
};

}  // namespace strand
