// The parameters of a stage as JSON, for benchmark records: every record
// `strand bench` and the bench/ programs print says what produced it. The
// keys are those of the command-line options (and of the `strand frangi` /
// `strand flow` summaries): sigmas, beta, c, polarity; sigma, mode; alpha,
// gamma, scale, ...
#pragma once

#include <any>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "strand/directional_blur.hpp"
#include "strand/frangi.hpp"
#include "strand/io/json.hpp"
#include "strand/stage.hpp"

namespace strand::eval {

// The Params of the stage `stage` (FrangiParams, BlurParams, FlowParams,
// RemapParams, ProjectionParams, ReprojectParams) as a JSON object; an empty
// any gives the stage's defaults. Throws InvalidArgument naming the stage
// when the any holds another type or the stage is unknown.
io::Json stageParamsJson(const std::string& stage, const std::any& params);

// The segmentation's parameters as the frangi command and its summaries
// write them: the Frangi keys plus "blur" ({sigma, mode}, or null).
io::Json segmentationParamsJson(const FrangiParams& frangi, const std::optional<BlurParams>& blur);

// {"frangi": {...}, "directional_blur": {...}}: each stage by name with the
// Params it was made with (Stage::parameters()); {} for a stage without
// Params, null for one stageParamsJson does not know (a new stage: add it
// there; tests/bench_params_test.cpp checks every registered one).
io::Json stagesParamsJson(const std::vector<std::unique_ptr<Stage>>& stages);

}  // namespace strand::eval
