// strand eval-frangi [--backend B] [--device D] [--json]
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/eval/frangi_accuracy.hpp"
#include "strand/io/json.hpp"

namespace strand::cli {
namespace {

struct EvalFrangiArgs {
  DeviceRequest device;
  bool json = false;
};

int runEvalFrangi(const EvalFrangiArgs& args) {
  auto backend = openBackend(args.device);
  const auto rows = eval::frangiAccuracyReport(*backend);
  if (args.json) {
    std::printf("%s\n", io::dumpJson(eval::accuracyJson(rows), 2).c_str());
  } else {
    std::printf("Frangi accuracy on synthetic Gaussian-profile lines (128x96), %s backend (%s)\n\n%s",
                toString(backend->kind()), backend->info().name.c_str(), eval::accuracyTable(rows).c_str());
  }
  return 0;
}

}  // namespace

Command addEvalFrangi(CLI::App& strand) {
  CLI::App* app =
      strand.add_subcommand("eval-frangi", "Frangi accuracy on synthetic lines with known geometry");
  auto args = std::make_shared<EvalFrangiArgs>();
  addBackendOptions(*app, args->device);
  app->add_flag("--json", args->json, "print JSON instead of a table");
  return {app, [args] { return runEvalFrangi(*args); }};
}

}  // namespace strand::cli
