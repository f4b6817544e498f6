#include "strand/cli/flow_pairs.hpp"

#include <memory>
#include <optional>

#include "strand/error.hpp"
#include "strand/frames_in_flight.hpp"

namespace strand::cli {

FlowPairStream streamFlowPairs(io::FrameSource& source, Backend& backend, const FlowParams& params,
                               const FlowPairOptions& options,
                               const std::function<void(FlowPair&, FrameResult&)>& done) {
  PipelineOptions po;
  po.inputs = {{"previous", 1}, {"image", 1}};
  po.framesInFlight = 2;
  po.warmupFrames = 0;
  po.readback = {"flow"};
  std::unique_ptr<Pipeline> pipeline;  // sized on the first frame
  FlowPairStream stream;
  FramesInFlight<FlowPair> inFlight(po.framesInFlight, [&](FlowPair& p, FrameResult& r) {
    ++stream.pairs;
    done(p, r);
  });
  std::optional<io::Frame> previous;
  Image previousGrey;
  while (auto frame = source.next()) {
    Image g = frame->grey(options.grey);
    if (previous) {
      if (!pipeline) {
        stream.width = g.width();
        stream.height = g.height();
        params.validate(stream.width, stream.height);
        if (options.onSize) options.onSize(stream.width, stream.height);
        pipeline = std::make_unique<Pipeline>(backend, stream.width, stream.height, po);
        pipeline->add(makeOpticalFlowStage(params));
      }
      inFlight.submit(
          *pipeline, {{"previous", previousGrey}, {"image", g}},
          {previous->index, frame->index, previous->timestampMs, options.keepGrey ? previousGrey : Image()});
    }
    previous = std::move(frame);
    previousGrey = std::move(g);
  }
  if (pipeline) inFlight.drain(*pipeline);
  require(stream.pairs > 0, ErrorCode::InvalidArgument, source.info().name,
          options.command + " needs at least two frames; " +
              (options.rangeGiven ? "the range" : "the input") + " gave " + (previous ? "one" : "none"));
  return stream;
}

}  // namespace strand::cli
