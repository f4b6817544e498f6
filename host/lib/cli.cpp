#include "strand_host/cli.hpp"

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "strand/error.hpp"
#include "strand_host/commands.hpp"

namespace strand::host {
namespace {

constexpr const char* kUsage =
    "usage: strand COMMAND [options]\n"
    "\n"
    "commands:\n"
    "  info [--json]                      backends, devices, drivers and features\n"
    "  frangi INPUT OUTPUT.tif [options]  thin-structure segmentation (Frangi + direction)\n"
    "      --backend cpu|vulkan|opencl|auto  (auto)     --device NAME|#INDEX   --fallback\n"
    "      --sigma S | --sigmas a,b,...      (2)        --beta B (0.5)   --c C|auto (15)\n"
    "      --bright | --dark                 (bright)   --channel -1|0|1|2 (-1: luma)\n"
    "      --direction FILE.tif   V' (or the blurred field with --blur), 2-channel float\n"
    "      --blur SIGMA   --blur-mode sign|tensor (sign)   --scale-out FILE.tif\n"
    "  bench STAGE --backend B --size WxH [--sigmas ...] [--frames N] [--wall] --json\n"
    "      STAGE: frangi | blur | segment (frangi + blur)\n"
    "  demo [--input IMAGE] [--out DIR]   segmentation on every backend, with a report\n"
    "  eval-blur [--json]                 direction error of the blur modes on synthetic threads\n"
    "\n"
    "exit codes: 0 ok, 2 bad input (one-line error), 1 internal failure\n";

std::string oneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n') c = ';';
  }
  while (!s.empty() && (s.back() == ';' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

int runCli(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "info") return cmdInfo(argc, argv);
    if (cmd == "frangi") return cmdFrangi(argc, argv);
    if (cmd == "bench") return cmdBench(argc, argv);
    if (cmd == "demo") return cmdDemo(argc, argv);
    if (cmd == "eval-blur") return cmdEvalBlur(argc, argv);
    std::fprintf(stderr, "strand: error: unknown command '%s' (try strand --help)\n", cmd.c_str());
    return 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "strand: error: %s\n", oneLine(e.what()).c_str());
    const bool internal = e.code() == ErrorCode::Internal || e.code() == ErrorCode::DeviceFailure ||
                          e.code() == ErrorCode::CompileFailure;
    return internal ? 1 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "strand: internal error: %s\n", oneLine(e.what()).c_str());
    return 1;
  }
}

}  // namespace strand::host
