// strand eval-frangi [--backend B] [--device D] [--json]
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/eval/frangi_accuracy.hpp"
#include "strand/io/json.hpp"

namespace strand::cli {

int cmdEvalFrangi(int argc, char** argv) {
  Args args(argc, argv, 2, kBackendOptions, {"json", "fallback"});
  auto backend = backendFromArgs(args);
  const auto rows = eval::frangiAccuracyReport(*backend);
  if (args.flag("json")) {
    std::printf("%s\n", io::dumpJson(eval::accuracyJson(rows), 2).c_str());
  } else {
    std::printf("Frangi accuracy on synthetic Gaussian-profile lines (128x96), %s backend (%s)\n\n%s",
                toString(backend->kind()), backend->info().name.c_str(), eval::accuracyTable(rows).c_str());
  }
  return 0;
}

}  // namespace strand::cli
