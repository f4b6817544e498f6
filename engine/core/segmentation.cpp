#include "strand/segmentation.hpp"

#include "strand/pipeline.hpp"
#include "strand/stages.hpp"

namespace strand {

SegmentationResult segment(Backend& backend, const Image& grey, const FrangiParams& frangi,
                           const std::optional<BlurParams>& blur) {
  PipelineOptions opt;
  opt.framesInFlight = 1;
  opt.warmupFrames = 0;
  opt.readback = {"vesselness", "direction", "scale"};
  if (blur) opt.readback.push_back("blurred_direction");
  validateImage(grey, 1, "segment input");
  Pipeline p(backend, grey.width(), grey.height(), opt);
  p.add(makeFrangiStage(frangi));
  if (blur) p.add(makeDirectionalBlurStage(*blur));
  FrameResult r = p.wait(p.submit(grey));
  SegmentationResult out;
  out.vesselness = std::move(r.outputs["vesselness"]);
  out.direction = std::move(r.outputs["direction"]);
  out.scale = std::move(r.outputs["scale"]);
  if (blur) out.blurred = std::move(r.outputs["blurred_direction"]);
  out.timings = std::move(r.stageTimes);
  return out;
}

}  // namespace strand
