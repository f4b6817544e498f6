// The Brox flow on every backend: vulkan and opencl must stay within the
// mean endpoint difference eval::tolerance::kFlowMeanEndpointPx of the cpu
// reference (they follow it operation for operation with red-black SOR, so
// the difference is float rounding, ~1e-7 px) and reach the same accuracy.
// Small frames keep lavapipe and PoCL fast.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cpu/cpu_backend.hpp"
#include "strand/eval/backend_validation.hpp"
#include "strand/eval/flow_eval_synthetic.hpp"
#include "strand/eval/tolerances.hpp"
#include "strand/optical_flow.hpp"
#include "strand/pipeline.hpp"
#include "support/test_support.hpp"

using namespace strand;
using namespace strand::test;

namespace {

struct Case {
  const char* name;
  eval::SyntheticFlowPair pair;
  FlowParams params;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  // Rotation + translation, defaults.
  const auto rigid = [](double x, double y, double* ox, double* oy) {
    const double c = std::cos(0.05), s = std::sin(0.05), cx = 47.5, cy = 35.5;
    *ox = cx + c * (x - cx) - s * (y - cy) + 1.7;
    *oy = cy + s * (x - cx) + c * (y - cy) - 0.9;
  };
  out.push_back({"rigid_defaults", eval::makeWarpedPair(96, 72, rigid, 21), FlowParams{}});
  // An object over a static background, mirrored borders, other iteration
  // counts and pyramid factor.
  FlowParams mirror;
  mirror.border = FlowBorder::Mirror;
  mirror.eta = 0.6f;
  mirror.outerIterations = 3;
  mirror.innerIterations = 1;
  mirror.sorIterations = 8;
  mirror.omega = 1.6f;
  mirror.presmooth = 0.0f;
  out.push_back({"object_mirror", eval::makeObjectPair(96, 72, 50, 36, 22, 15, -2.4, 1.3, 22), mirror});
  // A size that is no multiple of the workgroup (and odd, for red-black).
  const auto shift = [](double x, double y, double* ox, double* oy) {
    *ox = x + 3.3;
    *oy = y + 2.1;
  };
  out.push_back({"odd_size_translation", eval::makeWarpedPair(75, 53, shift, 23), FlowParams{}});
  return out;
}

}  // namespace

TEST(OpticalFlowBackends, GpuBackendsMatchCpu) {
  auto cpuBe = cpu::create();
  const auto all = cases();
  std::vector<Image> ref;
  for (const auto& c : all) {
    ref.push_back(estimateFlow(*cpuBe, c.pair.frame1, c.pair.frame2, c.params));
    // The cases themselves must be solved, or agreement means little.
    EXPECT_LT(eval::meanEndpointError(ref.back(), c.pair), 0.1) << c.name;
  }
  int compared = 0;
  for (BackendKind kind : availableBackends()) {
    if (kind == BackendKind::Cpu) continue;
    std::string why;
    auto be = makeBackend(kind, &why);
    ASSERT_TRUE(be) << why;
    const bool exactDriver = kind == BackendKind::OpenCL && be->info().api.find("PoCL") != std::string::npos;
    for (std::size_t i = 0; i < all.size(); ++i) {
      const Image got = estimateFlow(*be, all[i].pair.frame1, all[i].pair.frame2, all[i].params);
      ASSERT_EQ(got.channels(), 2);
      const double diff = eval::meanEndpointDifference(ref[i], got);
      std::printf("    %s %s: mean endpoint difference to cpu %.2e px%s\n", toString(kind), all[i].name, diff,
                  exactDriver ? " (PoCL: must be exact)" : "");
      // PoCL rounds as the cpu does (kernels/common.clh turns FP_CONTRACT
      // off; the flow has no sqrt/exp/atan2): measured exactly 0, so exact.
      EXPECT_LE(diff, exactDriver ? 0.0 : eval::tolerance::kFlowMeanEndpointPx)
          << toString(kind) << " " << all[i].name;
      ++compared;
    }
  }
  if (compared == 0) GTEST_SKIP() << "no GPU backend driver present (lavapipe/PoCL absent)";
}

// The stage in a video pipeline (two inputs, frames in flight) gives what
// estimateFlow gives for each pair, on every backend.
TEST(OpticalFlowBackends, VideoPipelineMatchesEstimateFlow) {
  const int w = 64, h = 48;
  std::vector<Image> video;
  for (int t = 0; t < 3; ++t) {
    const auto motion = [t](double x, double y, double* ox, double* oy) {
      *ox = x + 1.5 * t;
      *oy = y - 0.5 * t;
    };
    video.push_back(eval::makeWarpedPair(w, h, motion, 31).frame2);
  }
  FlowParams params;
  params.outerIterations = 3;
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto be = makeBackend(kind, &why);
    ASSERT_TRUE(be) << why;
    PipelineOptions opt;
    opt.inputs = {{"previous", 1}, {"image", 1}};
    opt.framesInFlight = 2;
    opt.warmupFrames = 0;
    opt.readback = {"flow"};
    Pipeline p(*be, w, h, opt);
    p.add(makeOpticalFlowStage(params));
    const std::uint64_t a = p.submit({{"previous", video[0]}, {"image", video[1]}});
    const std::uint64_t b = p.submit({{"previous", video[1]}, {"image", video[2]}});
    const FrameResult ra = p.wait(a), rb = p.wait(b);
    ASSERT_EQ(ra.stageTimes.size(), 1u);
    EXPECT_EQ(ra.stageTimes[0].label, "optical_flow");
    const Image ea = estimateFlow(*be, video[0], video[1], params);
    const Image eb = estimateFlow(*be, video[1], video[2], params);
    EXPECT_EQ(maxAbsDiff(ra.outputs.at("flow"), ea), 0.0f) << toString(kind);
    EXPECT_EQ(maxAbsDiff(rb.outputs.at("flow"), eb), 0.0f) << toString(kind);
    // Each pair moved by (1.5, -0.5).
    double mu = 0, mv = 0;
    const Image& f = rb.outputs.at("flow");
    for (int y = 8; y < h - 8; ++y)
      for (int x = 8; x < w - 8; ++x) {
        mu += f.at(x, y, 0);
        mv += f.at(x, y, 1);
      }
    const double n = (w - 16) * (h - 16);
    EXPECT_NEAR(mu / n, 1.5, 0.05) << toString(kind);
    EXPECT_NEAR(mv / n, -0.5, 0.05) << toString(kind);
  }
}
