// The stage registry: every stage and benchmark is listed once, builds from
// its defaults, runs on every backend, and bad names or parameter types are
// clear errors. Also the benchmark loop's frames in flight.
#include <gtest/gtest.h>

#include <any>
#include <set>

#include "strand/error.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/pipeline.hpp"
#include "strand/stages.hpp"
#include "support/test_support.hpp"

using namespace strand;
using namespace strand::test;

namespace {

// Stages whose defaults are incomplete (Q) and must be given.
const std::set<std::string> kNeedParams{"reproject"};

// Records which scratch buffer each frame gets: one per frame slot.
class SlotProbe final : public Stage {
 public:
  explicit SlotProbe(std::set<const void*>* slots) : slots_(slots) {}
  std::string name() const override { return "slot_probe"; }
  StageSpec setup() const override { return {{{"image", 1}}, {{"probe", 1}}}; }
  void validate(int, int) const override {}
  void compute(StageContext& ctx) override { slots_->insert(ctx.scratch("probe", 4).impl()); }

 private:
  std::set<const void*>* slots_;
};

}  // namespace

TEST(StageRegistry, NamesAreUniqueAndMatchTheStages) {
  std::set<std::string> stages, benches;
  for (const StageEntry& e : stageRegistry()) {
    EXPECT_TRUE(stages.insert(e.name).second) << e.name;
    EXPECT_FALSE(e.summary.empty()) << e.name;
    EXPECT_FALSE(e.params.empty()) << e.name;
    EXPECT_FALSE(e.benches.empty()) << e.name;
    for (const BenchEntry& b : e.benches) EXPECT_TRUE(benches.insert(b.name).second) << b.name;
    if (kNeedParams.count(e.name)) {
      EXPECT_THROW(e.make({}), Error) << e.name;
    } else {
      EXPECT_EQ(e.make({})->name(), e.name);
    }
  }
  EXPECT_EQ(stages.size(), 8u);
  EXPECT_EQ(benchRegistry().size(), benches.size());
  EXPECT_EQ(benchRegistry("stereo").size(), 4u);
}

TEST(StageRegistry, UnknownNamesAndWrongParamsAreInvalidArguments) {
  try {
    findStage("frangy");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("frangi, directional_blur"), std::string::npos) << e.what();
  }
  try {
    findBench("segmnet");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("segment"), std::string::npos) << e.what();
  }
  try {
    makeStage("frangi", std::any(BlurParams{}));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("frangi"), std::string::npos) << e.what();
  }
  FrangiParams bad;
  bad.sigmas = {-1.0f};
  EXPECT_THROW(makeStage("frangi", std::any(bad)), Error);
}

TEST(StageRegistry, ParametersReachTheStage) {
  // A one-scale and a two-scale Frangi differ in their "scale" output.
  FrangiParams two;
  two.sigmas = {1.5f, 2.5f};
  auto be = makeBackend(BackendKind::Cpu, nullptr);
  ASSERT_TRUE(be);
  PipelineOptions opt;
  opt.framesInFlight = 1;
  opt.readback = {"scale"};
  Image frame(64, 48, 1, 0.0f);
  for (int x = 0; x < 64; ++x) frame.at(x, 24) = 1.0f;
  float maxScale[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    Pipeline p(*be, 64, 48, opt);
    p.add(k == 0 ? makeStage("frangi") : makeStage("frangi", std::any(two)));
    const Image s = p.wait(p.submit(frame)).outputs.at("scale");
    maxScale[k] = maxAbs(s);
  }
  EXPECT_EQ(maxScale[0], 0.0f);
  EXPECT_EQ(maxScale[1], 1.0f);
}

TEST(StageRegistry, EveryBenchmarkRunsOnEveryBackend) {
  for (BackendKind kind : availableBackends()) {
    std::string why;
    auto be = makeBackend(kind, &why);
    ASSERT_TRUE(be) << why;
    for (const BenchEntry* b : benchRegistry()) {
      eval::StageBenchConfig cfg;
      cfg.stage = b->name;
      cfg.width = 40;
      cfg.height = 32;
      cfg.frames = 2;
      cfg.warmup = 1;
      const eval::StageBenchResult r = eval::benchStage(*be, cfg);
      EXPECT_EQ(r.stage, b->name);
      EXPECT_EQ(r.frames, 2) << b->name << " on " << toString(kind);
      EXPECT_GT(r.medianMs, 0.0) << b->name << " on " << toString(kind);
    }
  }
}

TEST(StageBench, FramesInFlightReachThePipeline) {
  auto be = makeBackend(BackendKind::Cpu, nullptr);
  ASSERT_TRUE(be);
  for (int inFlight : {1, 2, 3}) {
    std::set<const void*> slots;
    BenchCase c;
    c.inputs = {{"image", Image(16, 16, 1, 0.5f)}};
    c.stages.push_back(std::make_unique<SlotProbe>(&slots));
    c.timed = {"slot_probe"};
    c.readback = {"probe"};
    eval::StageBenchConfig cfg;
    cfg.stage = "probe";
    cfg.width = cfg.height = 16;
    cfg.frames = 6;
    cfg.warmup = 0;
    cfg.framesInFlight = inFlight;
    EXPECT_EQ(eval::runBenchCase(*be, std::move(c), cfg).frames, 6);
    EXPECT_EQ(slots.size(), static_cast<std::size_t>(inFlight));
  }
  eval::StageBenchConfig bad;
  bad.framesInFlight = 0;
  EXPECT_THROW(eval::benchStage(*be, bad), Error);
}
