// strand eval-frangi [--backend B] [--device D] [--json]
#include <cstdio>

#include "strand_host/commands.hpp"
#include "strand_host/frangi_accuracy.hpp"

namespace strand::host {

int cmdEvalFrangi(int argc, char** argv) {
  Args args(argc, argv, 2, kBackendOptions, {"json", "fallback"});
  auto backend = backendFromArgs(args);
  const auto rows = frangiAccuracyReport(*backend);
  if (args.flag("json")) {
    std::printf("%s\n", accuracyJson(rows).dump(2).c_str());
  } else {
    std::printf("Frangi accuracy on synthetic Gaussian-profile lines (128x96), %s backend (%s)\n\n%s",
                toString(backend->kind()), backend->info().name.c_str(), accuracyTable(rows).c_str());
  }
  return 0;
}

}  // namespace strand::host
