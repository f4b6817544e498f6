#include "strand/cli/cli.hpp"

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/stage_registry.hpp"

namespace strand::cli {
namespace {

std::string usage() {
  return "usage: strand COMMAND [options]\n"
         "\n"
         "commands:\n"
         "  info [--json]                      backends, devices, drivers and features\n"
         "  frangi INPUT OUTPUT.tif [options]  thin-structure segmentation (Frangi + direction)\n"
         "      --backend cpu|vulkan|opencl|auto  (auto)     --device NAME|#INDEX   --fallback\n"
         "      --sigma S | --sigmas a,b,...      (2)        --beta B (0.5)   --c C|auto (15)\n"
         "      --bright | --dark                 (bright)   --channel -1|0|1|2 (-1: luma)\n"
         "      --direction FILE.tif   V' (or the blurred field with --blur), 2-channel float\n"
         "      --blur SIGMA   --blur-mode sign|tensor (sign)   --scale-out FILE.tif\n"
         "  bench STAGE --backend B --size WxH [--sigmas ...] [--frames N] [--in-flight N] [--wall] --json\n"
         "      STAGE: " +
         benchNames() +
         "   (strand info lists each stage's benchmarks)\n"
         "  demo [--input IMAGE] [--out DIR]   segmentation on every backend, with a report\n"
         "  eval-blur [--json]                 direction error of the blur modes on synthetic threads\n"
         "  calibrate-stereo --left GLOB --right GLOB --board WxH --square MM --out rig.yml  two-camera rig\n"
         "      --pattern chessboard|circles (chessboard)  --min-views N (3)  --max-view-error PX (off)  "
         "--alpha "
         "A (0)\n"
         "  calibrate-mirror --image IMG --camera cam.yml --grid WxH --spacing MM --out mirror.yml  planar "
         "mirror\n"
         "      --nominal-distance M (metres; unset: closed-form start)  --nominal-theta DEG (0)  "
         "--nominal-phi "
         "DEG (45)\n"
         "      --pattern circles|chessboard (circles)  --mirror-side right|left  "
         "--direct-region/--mirror-region "
         "x,y,w,h\n"
         "      --solver lm|gn (lm)  --step-scale L (1)  --max-iterations N (100)  --fixed-pose\n"
         "  flow FRAME1 FRAME2 OUT.flo [options]  dense Brox 2004 optical flow (u right, v down)\n"
         "      --backend cpu|vulkan|opencl|auto  --device NAME|#INDEX  --visualize OUT.png (colour wheel)\n"
         "      --alpha A (0.08)  --gamma G (20)  --scale ETA (0.75)  --levels N (0: auto)  --min-size N "
         "(8)\n"
         "      --outer N (5)  --inner N (2)  --solver N (10 SOR sweeps)  --omega W (1.9)  --presmooth S "
         "(0.8)\n"
         "      --border clamp|mirror (clamp)\n"
         "      (bench flow: the same stage on a synthetic pair moved by (1.3, -0.7) px, default "
         "parameters)\n"
         "  eval-flow --dataset DIR [--backend B] [--json] [flow options]  EPE/AAE on Yosemite and Sintel\n"
         "  eval-frangi [--backend B] [--json] Frangi accuracy on synthetic lines with known geometry\n"
         "  motion-segment FRAME1 FRAME2 OUT_MASK.png [options]  tissue-motion needle localisation (Chen "
         "4.1.3)\n"
         "      --direction dx,dy (unset: undirected)  --lambda L (1.5)  --k K (2)\n"
         "      --previous MASK.png  --temporal-alpha A (3)  --flow-out F.tif  --residual-out F.tif  --json\n"
         "      flow options as for flow (--alpha is the flow smoothness; the temporal prior is "
         "--temporal-alpha)\n"
         "      --backend cpu|vulkan|opencl|auto  --device NAME|#INDEX  --fallback  --channel -1|0|1|2\n"
         "\n"
         "exit codes: 0 ok, 2 bad input (one-line error), 1 internal failure\n";
}

std::string oneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n') c = ';';
  }
  while (!s.empty() && (s.back() == ';' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

int runCli(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    std::fputs(usage().c_str(), argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "info") return cmdInfo(argc, argv);
    if (cmd == "frangi") return cmdFrangi(argc, argv);
    if (cmd == "bench") return cmdBench(argc, argv);
    if (cmd == "demo") return cmdDemo(argc, argv);
    if (cmd == "eval-blur") return cmdEvalBlur(argc, argv);
    if (cmd == "calibrate-stereo") return cmdCalibrateStereo(argc, argv);
    if (cmd == "calibrate-mirror") return cmdCalibrateMirror(argc, argv);
    if (cmd == "flow") return cmdFlow(argc, argv);
    if (cmd == "eval-flow") return cmdEvalFlow(argc, argv);
    if (cmd == "eval-frangi") return cmdEvalFrangi(argc, argv);
    if (cmd == "motion-segment") return cmdMotionSegment(argc, argv);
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

}  // namespace strand::cli
