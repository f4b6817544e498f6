// strand eval-flow --dataset DIR [--backend B] [--json] [flow options]
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/eval/flow_eval.hpp"
#include "strand/io/json.hpp"

namespace strand::cli {
namespace {

struct EvalFlowArgs {
  std::string dataset;
  DeviceRequest device;
  FlowOptions flow;
  bool json = false;
};

int runEvalFlow(const EvalFlowArgs& args) {
  const FlowParams params = args.flow.params();
  auto backend = openBackend(args.device);
  const eval::FlowEvalReport r = eval::evaluateFlowDataset(*backend, args.dataset, params);
  if (args.json) {
    std::printf("%s\n", io::dumpJson(eval::flowEvalJson(r), 2).c_str());
  } else {
    std::printf("Brox optical flow on %s (%s), dataset %s\n\n%s", r.backend.c_str(), r.device.c_str(),
                args.dataset.c_str(), eval::flowEvalTable(r).c_str());
  }
  return 0;
}

}  // namespace

Command addEvalFlow(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand("eval-flow", "flow EPE/AAE on the Yosemite and Sintel pairs");
  auto args = std::make_shared<EvalFlowArgs>();
  addText(*app, "--dataset", args->dataset, "the evaluation pairs (e.g. ../shared/data/flow)")
      ->type_name("DIR")
      ->required();
  addBackendOptions(*app, args->device);
  addMaxPixelsOption(*app);
  app->add_flag("--json", args->json, "print JSON instead of a table");
  addFlowOptions(*app, args->flow);
  return {app, [args] { return runEvalFlow(*args); }};
}

}  // namespace strand::cli
