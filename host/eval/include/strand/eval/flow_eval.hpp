// Optical-flow accuracy: endpoint error (EPE) and angular error (AAE,
// Barron et al. 1994) against ground truth, and the public benchmark pairs
// of `strand eval-flow` (Yosemite yos9 -> yos10, the MPI-Sintel pairs; see
// ../shared/data/README.md for the layout).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "strand/backend.hpp"
#include "strand/image.hpp"
#include "strand/io/json.hpp"
#include "strand/optical_flow.hpp"

namespace strand::eval {

struct FlowErrors {
  double epe = 0;  // mean endpoint error, pixels
  double aae = 0;  // mean angular error of (u, v, 1), degrees
  long pixels = 0;
};

// Errors over the pixels where include is non-zero (all pixels when include
// is empty) and the truth is known (isKnownFlow). Throws InvalidImage when
// the sizes or channel counts differ.
FlowErrors flowErrors(const Image& flow, const Image& truth, const std::vector<std::uint8_t>& include = {});

// One evaluated pair.
struct FlowEvalPair {
  std::string name;  // "yosemite", "sintel/clean_easy", ...
  int width = 0, height = 0;
  double seconds = 0;                                       // estimateFlow wall time
  std::vector<std::pair<std::string, FlowErrors>> regions;  // "all", "no sky", "noc", ...
};

struct FlowEvalReport {
  std::string backend, device;
  FlowParams params;
  std::vector<FlowEvalPair> pairs;
  std::vector<std::string> skipped;  // data folders that were absent
};

// Runs every pair found under dir (yosemite/, sintel/*/). Throws Io when the
// folder holds none of them or a file is unreadable.
FlowEvalReport evaluateFlowDataset(Backend& backend, const std::string& dir, const FlowParams& params);

std::string flowEvalTable(const FlowEvalReport& report);
io::Json flowEvalJson(const FlowEvalReport& report);

}  // namespace strand::eval
