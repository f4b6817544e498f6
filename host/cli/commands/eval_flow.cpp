// strand eval-flow --dataset DIR [--backend B] [--json] [flow options]
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/eval/flow_eval.hpp"
#include "strand/io/json.hpp"

namespace strand::cli {

int cmdEvalFlow(int argc, char** argv) {
  Args args(argc, argv, 2, merge({kBackendOptions, kFlowOptions, {"dataset"}}), {"json", "fallback"});
  require(args.positional().empty(), ErrorCode::InvalidArgument, "eval-flow",
          "unexpected argument '" + (args.positional().empty() ? std::string() : args.positional()[0]) +
              "' (strand eval-flow --dataset DIR [--json])");
  const auto dir = args.value("dataset");
  require(dir.has_value(), ErrorCode::InvalidArgument, "eval-flow",
          "--dataset DIR is required (e.g. ../shared/data/flow)");
  const FlowParams params = flowFromArgs(args);
  auto backend = backendFromArgs(args);
  const eval::FlowEvalReport r = eval::evaluateFlowDataset(*backend, *dir, params);
  if (args.flag("json")) {
    std::printf("%s\n", io::dumpJson(eval::flowEvalJson(r), 2).c_str());
  } else {
    std::printf("Brox optical flow on %s (%s), dataset %s\n\n%s", r.backend.c_str(), r.device.c_str(),
                dir->c_str(), eval::flowEvalTable(r).c_str());
  }
  return 0;
}

}  // namespace strand::cli
