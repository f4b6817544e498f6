// The project's JSON (strand::io::Json, nlohmann::ordered_json): doubles
// round-trip through the written text exactly, keys keep insertion order,
// non-finite numbers are written as null, floats print as their shortest
// decimal, dump(2) has the layout the command outputs always had, and
// dumpJson keeps the output valid JSON when a string is not UTF-8.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "strand/eval/flow_eval.hpp"
#include "strand/eval/stage_bench.hpp"
#include "strand/io/json.hpp"

using namespace strand;

namespace {

eval::StageBenchResult sampleResult() {
  eval::StageBenchResult r;
  r.stage = "frangi";
  r.backend = "cpu";
  r.device = "host cpu";
  r.timing = "device";
  r.width = 640;
  r.height = 480;
  r.frames = 30;
  r.medianMs = 0.1 + 0.2;  // 0.30000000000000004: needs all 17 digits
  r.p90Ms = 1.0 / 3.0;
  r.mpixPerS = 1234567.891011121314;
  return r;
}

}  // namespace

TEST(JsonIo, DoublesRoundTripWithFullPrecision) {
  const eval::StageBenchResult r = sampleResult();
  for (int indent : {-1, 2}) {
    const io::Json back = io::Json::parse(r.toJson().dump(indent));
    EXPECT_EQ(back.at("median_ms").get<double>(), r.medianMs);
    EXPECT_EQ(back.at("p90_ms").get<double>(), r.p90Ms);
    EXPECT_EQ(back.at("mpix_per_s").get<double>(), r.mpixPerS);
    EXPECT_EQ(back.at("width").get<int>(), 640);
  }
  // Extremes too, not just "nice" values.
  for (double v : {std::numeric_limits<double>::min(), std::numeric_limits<double>::max(),
                   std::numeric_limits<double>::denorm_min(), -std::nextafter(1.0, 2.0), 6.02214076e23}) {
    const io::Json j = {{"v", v}};
    EXPECT_EQ(io::Json::parse(j.dump()).at("v").get<double>(), v) << j.dump();
  }
}

TEST(JsonIo, KeysKeepInsertionOrder) {
  // (a result built by hand: no warmup, frames_in_flight or params; the input is the synthetic one)
  const std::vector<std::string> expected{"stage",     "backend", "device",     "width",  "height", "frames",
                                          "median_ms", "p90_ms",  "mpix_per_s", "timing", "input"};
  io::Json j = sampleResult().toJson();
  j["case"] = "frangi-1";  // appended, as strand_bench does
  std::vector<std::string> keys;
  const io::Json back = io::Json::parse(j.dump());
  for (const auto& [key, value] : back.items()) keys.push_back(key);
  std::vector<std::string> withCase = expected;
  withCase.push_back("case");
  EXPECT_EQ(keys, withCase);

  io::Json z = io::Json::object();
  z["zeta"] = 1;
  z["alpha"] = 2;
  z["zeta"] = 3;  // replaced in place, not moved to the end
  EXPECT_EQ(z.dump(), R"({"zeta":3,"alpha":2})");
}

TEST(JsonIo, NonFiniteNumbersAreWrittenAsNull) {
  eval::StageBenchResult r = sampleResult();
  r.medianMs = r.p90Ms = r.mpixPerS = std::nan("");  // what the benches record for a failed row
  const io::Json back = io::Json::parse(r.toJson().dump());
  EXPECT_TRUE(back.at("median_ms").is_null());
  EXPECT_TRUE(back.at("p90_ms").is_null());
  EXPECT_TRUE(back.at("mpix_per_s").is_null());
  const io::Json inf = {{"inf", std::numeric_limits<double>::infinity()}};
  EXPECT_EQ(inf.dump(), R"({"inf":null})");
}

TEST(JsonIo, FloatsPrintAsTheirShortestDecimal) {
  EXPECT_EQ(io::jsonFloat(0.08f), 0.08);
  EXPECT_EQ(io::jsonFloat(1.9f), 1.9);
  for (float f : {0.08f, 0.001f, 1.9f, 3.14159274f, 1e-30f, 3.4e38f, -0.75f}) {
    EXPECT_EQ(static_cast<float>(io::jsonFloat(f)), f) << f;  // nothing of the float is lost
  }
  EXPECT_TRUE(std::isnan(io::jsonFloat(std::numeric_limits<float>::quiet_NaN())));
  // FlowParams are floats: the eval-flow report shows them as set.
  eval::FlowEvalReport report;
  const std::string params = eval::flowEvalJson(report).at("params").dump();
  EXPECT_NE(params.find(R"("alpha":0.08,)"), std::string::npos) << params;
  EXPECT_NE(params.find(R"("omega":1.9,)"), std::string::npos) << params;
}

TEST(JsonIo, IndentedLayout) {
  const io::Json j = {{"a", 1},
                      {"b", io::Json::array({1.5, "x"})},
                      {"c", io::Json::object()},
                      {"d", io::Json::array()},
                      {"e", {{"f", true}}}};
  EXPECT_EQ(j.dump(2),
            "{\n"
            "  \"a\": 1,\n"
            "  \"b\": [\n"
            "    1.5,\n"
            "    \"x\"\n"
            "  ],\n"
            "  \"c\": {},\n"
            "  \"d\": [],\n"
            "  \"e\": {\n"
            "    \"f\": true\n"
            "  }\n"
            "}");
}

TEST(JsonIo, DumpJsonReplacesBytesThatAreNotUtf8) {
  // A Linux file name may be any bytes; the output stays valid JSON.
  const io::Json j = {{"path", std::string("/tmp/m\xff.png")}, {"name", "caf\xc3\xa9"}};
  EXPECT_THROW(static_cast<void>(j.dump()), io::Json::type_error);
  EXPECT_EQ(io::dumpJson(j), "{\"path\":\"/tmp/m\xef\xbf\xbd.png\",\"name\":\"caf\xc3\xa9\"}");
  EXPECT_EQ(io::dumpJson(j, 2), io::Json::parse(io::dumpJson(j)).dump(2));
}
