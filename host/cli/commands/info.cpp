// strand info: what this machine offers, per backend.
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/device.hpp"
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
      params.push(io::Json::object().set("name", p.name).set("default", p.defaultValue).set("help", p.help));
      paramText += (paramText.empty() ? "" : ", ") + p.name + " (" + p.defaultValue + ")";
    }
    io::Json benches = io::Json::array();
    std::string benchText;
    for (const BenchEntry& b : e.benches) {
      benches.push(io::Json::object().set("name", b.name).set("group", b.group).set("summary", b.summary));
      benchText += (benchText.empty() ? "" : ", ") + b.name;
    }
    stages.push(io::Json::object()
                    .set("name", e.name)
                    .set("summary", e.summary)
                    .set("params", std::move(params))
                    .set("benchmarks", std::move(benches)));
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
    b.set("backend", toString(k)).set("available", !devs.empty());
    if (devs.empty()) b.set("reason", why);
    text += std::string(toString(k)) + ": " + (devs.empty() ? "unavailable (" + why + ")" : "") + "\n";
    io::Json list = io::Json::array();
    for (const auto& d : devs) {
      io::Json j = io::Json::object();
      j.set("index", d.index)
          .set("name", d.name)
          .set("type", toString(d.type))
          .set("driver", d.driver)
          .set("api", d.api)
          .set("subgroup_size", static_cast<double>(d.subgroupSize))
          .set("fp16", d.fp16)
          .set("fp64", d.fp64)
          .set("float_atomics", d.floatAtomics)
          .set("global_memory_mib", static_cast<double>(d.globalMemoryBytes) / (1024.0 * 1024.0))
          .set("max_workgroup_invocations", static_cast<double>(d.maxWorkgroupInvocations))
          .set("shared_memory_bytes", static_cast<double>(d.sharedMemoryBytes))
          .set("compute_units", static_cast<double>(d.computeUnits));
      list.push(std::move(j));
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
    b.set("devices", std::move(list));
    backends.push(std::move(b));
  }
  io::Json stages = stagesJson(text);
  if (args.json) {
    io::Json root = io::Json::object();
    root.set("backends", std::move(backends));
    root.set("stages", std::move(stages));
    std::printf("%s\n", root.dump(2).c_str());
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
