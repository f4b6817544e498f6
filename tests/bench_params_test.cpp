// The parameters in every benchmark record: each stage's Params as JSON
// (eval::stageParamsJson), Stage::parameters() giving back what a stage was
// made with, every registry benchmark's record naming each stage it ran, and
// the frame-fed inputs refusing the benchmarks that need more than frames.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "strand/device.hpp"
#include "strand/error.hpp"
#include "strand/eval/bench_inputs.hpp"
#include "strand/eval/frame_bench_inputs.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/eval/stage_params_json.hpp"
#include "strand/stages.hpp"

using namespace strand;

namespace {

TEST(StageParamsJson, FrangiParamsAsTheOptionsNameThem) {
  FrangiParams p;
  p.sigmas = {1.5f, 3.0f};
  p.cAuto = true;
  p.polarity = Polarity::Dark;
  p.beta = 0.7f;
  const io::Json j = eval::stageParamsJson("frangi", p);
  EXPECT_EQ(j.at("sigmas"), io::Json::parse("[1.5, 3]"));
  EXPECT_EQ(j.at("c"), "auto");
  EXPECT_EQ(j.at("polarity"), "dark");
  EXPECT_DOUBLE_EQ(j.at("beta").get<double>(), 0.7);  // 0.7, not 0.699999988
  p.cAuto = false;
  p.c = 4.0f;
  EXPECT_EQ(eval::stageParamsJson("frangi", p).at("c"), 4);
}

TEST(StageParamsJson, EmptyIsTheDefaultsAndAnotherTypeIsAnError) {
  EXPECT_EQ(eval::stageParamsJson("directional_blur", {}).at("sigma"), BlurParams{}.sigma);
  EXPECT_EQ(eval::stageParamsJson("optical_flow", {}).at("outer"), FlowParams{}.outerIterations);
  EXPECT_THROW(eval::stageParamsJson("frangi", BlurParams{}), Error);
  EXPECT_THROW(eval::stageParamsJson("no_such_stage", {}), Error);
}

TEST(StageParamsJson, StagesGiveBackTheParamsTheyWereMadeWith) {
  BlurParams blur{2.5f, BlurMode::Tensor};
  const auto stage = makeDirectionalBlurStage(blur);
  const io::Json j = eval::stageParamsJson(stage->name(), stage->parameters());
  EXPECT_EQ(j.at("sigma"), 2.5);
  EXPECT_EQ(j.at("mode"), "tensor");
}

TEST(StageBenchRecord, EveryBenchmarkNamesTheParamsOfEachStageItRan) {
  auto be = createBackend({"cpu", "", false});
  for (const BenchEntry* b : benchRegistry()) {
    eval::StageBenchConfig cfg;
    cfg.stage = b->name;
    cfg.width = 40;
    cfg.height = 32;
    cfg.frames = 1;
    cfg.warmup = 0;
    eval::SyntheticBenchInputs inputs;
    std::set<std::string> ran;
    for (const auto& s : b->build({cfg.width, cfg.height, &cfg.params, &inputs}).stages)
      ran.insert(s->name());
    const io::Json j = eval::benchStage(*be, cfg).toJson();
    EXPECT_EQ(j.at("backend"), "cpu") << b->name;
    EXPECT_FALSE(j.at("device").get<std::string>().empty()) << b->name;
    EXPECT_EQ(j.at("input"), "synthetic") << b->name;
    std::set<std::string> recorded;
    for (const auto& [stage, params] : j.at("params").items()) {
      recorded.insert(stage);
      EXPECT_FALSE(params.empty()) << b->name << ": " << stage;
    }
    EXPECT_EQ(recorded, ran) << b->name;
  }
}

TEST(FrameBenchInputs, RefusesWhatFramesCannotGiveNamingTheBenchmark) {
  eval::FrameBenchInputs inputs("remap");
  const Image frame(8, 8, 1, 0.5f);
  inputs.setFrames(nullptr, frame);
  EXPECT_EQ(inputs.scene(8, 8).at(3, 3), 0.5f);
  EXPECT_FALSE(inputs.wantsPairs());
  try {
    inputs.rectificationMap(8, 8);
    FAIL() << "a rectification map from frames";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("remap"), std::string::npos) << e.what();
  }
  const Image next(8, 8, 1, 0.25f);
  inputs.setFrames(&frame, next);
  const auto pair = inputs.movingPair(8, 8);
  EXPECT_TRUE(inputs.wantsPairs());
  EXPECT_EQ(pair.at("previous").at(0, 0), 0.5f);
  EXPECT_EQ(pair.at("image").at(0, 0), 0.25f);
}

}  // namespace
