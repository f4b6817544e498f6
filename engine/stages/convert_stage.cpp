// The convert stage as a pipeline operator: ConvertParams, the cpu
// implementation and the shared GPU dispatch (gpu/convert.cpp). Pipelines
// run it themselves for submit(ImageView) and submit(DeviceFrameView); the
// registry entry makes it benchmarkable like any other stage.
#include <cstring>

#include "cpu/convert.hpp"
#include "cpu/cpu_backend.hpp"
#include "gpu/convert.hpp"
#include "stages/backend_stage.hpp"
#include "strand/convert.hpp"
#include "strand/error.hpp"
#include "strand/stage_registry.hpp"

namespace strand {
namespace {

class ConvertStage final : public BackendStage<ConvertParams, gpu::encodeConvert> {
 public:
  using BackendStage::BackendStage;
  std::string name() const override { return "convert"; }
  // "raw" is a byte buffer; its channel count only names it as one port.
  StageSpec setup() const override { return {{{"raw", 1}}, {{"image", 1}}}; }

 private:
  void computeCpu(StageContext& ctx) override {
    const DeviceImage& raw = ctx.input("raw");
    const DeviceImage& dst = ctx.output("image");
    require(raw.buffer.bytes() >= params().rawBytes(dst.width, dst.height), ErrorCode::Internal, "convert",
            "raw buffer smaller than the frame");
    ctx.commands().hostTask([r = raw, d = dst, p = params()] {
      cpu::convert(reinterpret_cast<const std::uint32_t*>(cpu::hostData(r.buffer)), cpu::hostData(d.buffer),
                   d.width, d.height, p);
    });
  }
};

// The scene as BGRx u8 pixels (x = 0), four bytes per pixel packed into one
// float each: the words stay finite floats, so the frame travels as a
// 1-channel Image through the benchmark's uploads.
Image bgrxScene(const Image& grey) {
  Image raw(grey.width(), grey.height(), 1);
  for (int y = 0; y < grey.height(); ++y) {
    for (int x = 0; x < grey.width(); ++x) {
      const float v = grey.row(y)[x];
      const auto b = static_cast<unsigned char>(v <= 0.0f ? 0 : v >= 1.0f ? 255 : v * 255.0f + 0.5f);
      const unsigned char px[4] = {b, b, b, 0};
      std::memcpy(raw.row(y) + x, px, 4);
    }
  }
  return raw;
}

}  // namespace

std::unique_ptr<Stage> makeConvertStage(const ConvertParams& params) {
  return std::make_unique<ConvertStage>(params);
}

StageEntry convertStageEntry() {
  StageEntry e;
  e.name = "convert";
  e.summary = "a caller's raw u8/u16/f32 grey or colour frame (any row stride) to the float grey image";
  const ConvertParams d;
  e.params = {
      {"type", toString(d.type), "sample type: u8 (/255), u16 (/65535) or f32 (as is)"},
      {"layout", toString(d.layout),
       "grey, bgr, rgb, bgra or rgba (4th sample ignored); colour: BT.601 luma"},
      {"stride", paramText(static_cast<int>(d.strideBytes)), "bytes from one row to the next; 0: packed"}};
  e.make = [](const std::any& p) { return makeConvertStage(paramsFromAny<ConvertParams>(p, "convert")); };
  e.benches.push_back(
      {"convert", "embedding", "the suture scene as a BGRx u8 frame to grey", [](const BenchRequest& r) {
         BenchCase c;
         c.inputs = {{"raw", bgrxScene(r.inputs->scene(r.width, r.height))}};
         ConvertParams p;
         p.layout = PixelLayout::BGRA;
         c.stages.push_back(makeConvertStage(p));
         c.timed = {"convert"};
         c.readback = {"image"};
         return c;
       }});
  return e;
}

}  // namespace strand
