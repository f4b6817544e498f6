// strand info: what this machine offers, per backend.
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/device.hpp"
#include "strand/eval/backend_validation.hpp"
#include "strand/io/json.hpp"
#include "strand/stage_registry.hpp"

namespace strand::cli {
namespace {

// The stage registry: every stage with its parameters and benchmarks.
io::Json stagesJson(std::string& text) {
  io::Json stages = io::Json::array();
  text += "stages:\n";
  for (const StageEntry& e : stageRegistry()) {
    io::Json params = io::Json::array();
    std::string paramText;
    for (const ParamDoc& p : e.params) {
      params.push_back({{"name", p.name}, {"default", p.defaultValue}, {"help", p.help}});
      paramText += (paramText.empty() ? "" : ", ") + p.name + " (" + p.defaultValue + ")";
    }
    io::Json benches = io::Json::array();
    std::string benchText;
    for (const BenchEntry& b : e.benches) {
      benches.push_back({{"name", b.name}, {"group", b.group}, {"summary", b.summary}, {"unit", b.unit}});
      benchText += (benchText.empty() ? "" : ", ") + b.name;
    }
    stages.push_back({{"name", e.name},
                      {"summary", e.summary},
                      {"params", std::move(params)},
                      {"benchmarks", std::move(benches)}});
    text += "  " + e.name + ": " + e.summary + "\n     params: " + paramText + "\n     bench: " + benchText +
            "\n";
  }
  return stages;
}

struct InfoArgs {
  bool json = false;
};

}  // namespace

static int runInfo(const InfoArgs& args) {
  io::Json backends = io::Json::array();
  std::string text;
  for (BackendKind k : {BackendKind::Cpu, BackendKind::Vulkan, BackendKind::OpenCL}) {
    std::string why;
    const auto devs = enumerateDevices(k, &why);
    io::Json b = io::Json::object();
    b["backend"] = toString(k);
    b["available"] = !devs.empty();
    if (devs.empty()) b["reason"] = why;
    text += std::string(toString(k)) + ": " + (devs.empty() ? "unavailable (" + why + ")" : "") + "\n";
    io::Json list = io::Json::array();
    for (const auto& d : devs) {
      list.push_back(eval::deviceJson(d));
      char line[512];
      std::snprintf(line, sizeof line,
                    "  #%d %s [%s]\n     driver: %s | api: %s\n     subgroup %u, fp16 %s, fp64 %s, "
                    "float atomics %s, %u CUs, %.0f MiB, shared %u B, max group %u\n",
                    d.index, d.name.c_str(), toString(d.type), d.driver.c_str(), d.api.c_str(),
                    d.subgroupSize, d.fp16 ? "yes" : "no", d.fp64 ? "yes" : "no",
                    d.floatAtomics ? "yes" : "no", d.computeUnits,
                    static_cast<double>(d.globalMemoryBytes) / (1024.0 * 1024.0), d.sharedMemoryBytes,
                    d.maxWorkgroupInvocations);
      text += line;
    }
    b["devices"] = std::move(list);
    backends.push_back(std::move(b));
  }
  io::Json stages = stagesJson(text);
  if (args.json) {
    io::Json root = io::Json::object();
    root["backends"] = std::move(backends);
    root["stages"] = std::move(stages);
    std::printf("%s\n", io::dumpJson(root, 2).c_str());
  } else {
    std::fputs(text.c_str(), stdout);
  }
  return 0;
}

Command addInfo(CLI::App& strand) {
  CLI::App* app = strand.add_subcommand("info", "backends, devices, drivers and features; the stages");
  auto args = std::make_shared<InfoArgs>();
  app->add_flag("--json", args->json, "print JSON instead of text");
  return {app, [args] { return runInfo(*args); }};
}

}  // namespace strand::cli
