#include "strand/stage_registry.hpp"

#include <cstdio>

#include "stages/stage_list.hpp"
#include "strand/error.hpp"

namespace strand {

#define STRAND_DECLARE_STAGE_ENTRY(name) StageEntry name##StageEntry();
STRAND_FOR_EACH_STAGE(STRAND_DECLARE_STAGE_ENTRY)
#undef STRAND_DECLARE_STAGE_ENTRY

std::string paramText(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", value);
  return buf;
}

std::string paramText(const std::vector<float>& values) {
  std::string out;
  for (float v : values) out += (out.empty() ? "" : ",") + paramText(v);
  return out;
}

void throwWrongParams(const std::string& stage) {
  throw Error(ErrorCode::InvalidArgument, stage, "the parameters given are not this stage's Params type");
}

const std::vector<StageEntry>& stageRegistry() {
  static const std::vector<StageEntry> entries = [] {
    std::vector<StageEntry> v;
#define STRAND_ADD_STAGE_ENTRY(name) v.push_back(name##StageEntry());
    STRAND_FOR_EACH_STAGE(STRAND_ADD_STAGE_ENTRY)
#undef STRAND_ADD_STAGE_ENTRY
    return v;
  }();
  return entries;
}

namespace {

std::string stageNames() {
  std::string out;
  for (const StageEntry& e : stageRegistry()) out += (out.empty() ? "" : ", ") + e.name;
  return out;
}

}  // namespace

const StageEntry& findStage(const std::string& name) {
  for (const StageEntry& e : stageRegistry()) {
    if (e.name == name) return e;
  }
  throw Error(ErrorCode::InvalidArgument, "stage",
              "unknown stage '" + name + "' (expected " + stageNames() + ")");
}

std::unique_ptr<Stage> makeStage(const std::string& name, const std::any& params) {
  return findStage(name).make(params);
}

std::vector<const BenchEntry*> benchRegistry(const std::string& group) {
  std::vector<const BenchEntry*> out;
  for (const StageEntry& e : stageRegistry()) {
    for (const BenchEntry& b : e.benches) {
      if (group.empty() || b.group == group) out.push_back(&b);
    }
  }
  return out;
}

std::string benchNames(const std::string& separator) {
  std::string out;
  for (const BenchEntry* b : benchRegistry()) out += (out.empty() ? "" : separator) + b->name;
  return out;
}

const BenchEntry& findBench(const std::string& name) {
  for (const BenchEntry* b : benchRegistry()) {
    if (b->name == name) return *b;
  }
  throw Error(ErrorCode::InvalidArgument, "bench",
              "unknown stage '" + name + "' (expected " + benchNames(", ") + ")");
}

}  // namespace strand
