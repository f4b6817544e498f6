// Pipeline: named ports, frames in flight, readback of requested ports only,
// latency statistics, and its errors.
#include <gtest/gtest.h>

#include "cpu/cpu_backend.hpp"
#include "strand/error.hpp"
#include "strand/pipeline.hpp"
#include "strand/segmentation.hpp"
#include "strand/stages.hpp"
#include "support/synthetic.hpp"
#include "support/test_support.hpp"

using namespace strand;
using namespace strand::test;

namespace {

Image frameAt(int t) {
  return eval::renderLines(64, 48, {{32.0 + t, 24.0, 0.3 + 0.2 * t, 1.5, 0.4}}, 0.3);
}

}  // namespace

TEST(Pipeline, FramesInFlightGiveTheSameResultsAsOneShot) {
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto be = makeBackend(kind, &why);
    ASSERT_TRUE(be) << why;
    FrangiParams fp;
    fp.sigmas = {1.5f, 2.5f};
    BlurParams bp{1.0f, BlurMode::Sign};
    PipelineOptions opt;
    opt.framesInFlight = 2;
    opt.warmupFrames = 1;
    opt.readback = {"vesselness", "blurred_direction"};
    Pipeline p(*be, 64, 48, opt);
    p.add(makeFrangiStage(fp)).add(makeDirectionalBlurStage(bp));
    // Submit frame t+1 before consuming frame t.
    std::vector<std::uint64_t> ids;
    ids.push_back(p.submit(frameAt(0)));
    for (int t = 1; t < 5; ++t) {
      ids.push_back(p.submit(frameAt(t)));
      FrameResult r = p.wait(ids[static_cast<std::size_t>(t - 1)]);
      const auto ref = segment(*be, frameAt(t - 1), fp, bp);
      EXPECT_EQ(r.outputs.size(), 2u);
      EXPECT_EQ(r.outputs.count("direction"), 0u) << "only requested ports are read back";
      EXPECT_EQ(maxAbsDiff(r.outputs.at("vesselness"), ref.vesselness), 0.0f) << toString(kind);
      EXPECT_EQ(maxAbsDiff(r.outputs.at("blurred_direction"), ref.blurred), 0.0f) << toString(kind);
      ASSERT_EQ(r.stageTimes.size(), 2u);
      EXPECT_EQ(r.stageTimes[0].label, "frangi");
      EXPECT_EQ(r.stageTimes[1].label, "directional_blur");
      EXPECT_GT(r.latencyMs, 0.0);
    }
    p.wait(ids.back());
    const auto lat = p.latency();
    ASSERT_FALSE(lat.empty());
    EXPECT_EQ(lat[0].frames, 4);  // 5 frames, 1 warm-up skipped
    EXPECT_GE(lat[0].p90Ms, lat[0].medianMs);
    EXPECT_THROW(p.wait(ids[0]), Error) << "a frame is handed out once";
  }
}

TEST(Pipeline, MoreFramesThanSlotsStillReturnEveryResult) {
  auto be = cpu::create();
  PipelineOptions opt;
  opt.framesInFlight = 2;
  opt.readback = {"vesselness"};
  Pipeline p(*be, 64, 48, opt);
  p.add(makeFrangiStage({}));
  std::vector<std::uint64_t> ids;
  for (int t = 0; t < 5; ++t) ids.push_back(p.submit(frameAt(t)));
  for (auto id : ids) {
    FrameResult r = p.wait(id);
    EXPECT_EQ(r.frame, id);
    EXPECT_EQ(r.outputs.at("vesselness").width(), 64);
  }
}

TEST(Pipeline, WiringErrorsAreReported) {
  auto be = cpu::create();
  {
    PipelineOptions opt;
    opt.readback = {"blurred_direction"};
    Pipeline p(*be, 64, 48, opt);
    p.add(makeDirectionalBlurStage({}));  // needs "direction", nobody makes it
    EXPECT_THROW(p.submit(frameAt(0)), Error);
  }
  {
    PipelineOptions opt;
    opt.readback = {"nonexistent"};
    Pipeline p(*be, 64, 48, opt);
    p.add(makeFrangiStage({}));
    EXPECT_THROW(p.submit(frameAt(0)), Error);
  }
  EXPECT_THROW(Pipeline(*be, 0, 48), Error);
  PipelineOptions bad;
  bad.framesInFlight = 0;
  EXPECT_THROW(Pipeline(*be, 64, 48, bad), Error);
}

TEST(Pipeline, FrameErrorsNameTheProblem) {
  auto be = cpu::create();
  PipelineOptions opt;
  opt.readback = {"vesselness"};
  Pipeline p(*be, 64, 48, opt);
  p.add(makeFrangiStage({}));
  try {
    p.submit(Image(32, 48, 1));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidImage);
    EXPECT_NE(std::string(e.what()).find("64x48"), std::string::npos) << e.what();
  }
  Image nan = frameAt(0);
  nan.at(3, 4) = std::numeric_limits<float>::quiet_NaN();
  try {
    p.submit(nan);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("(3, 4)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(p.submit(Image(64, 48, 2)), Error);
  EXPECT_THROW(p.submit(Image()), Error);
}
