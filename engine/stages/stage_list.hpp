// Every stage of the engine, one line each. X(name) registers the StageEntry
// returned by nameStageEntry(), defined next to the stage in
// engine/stages/<stage>_stage.cpp. The order is the order of `strand info`
// and of the benchmark lists.
#pragma once

#define STRAND_FOR_EACH_STAGE(X) \
  X(frangi)                      \
  X(directionalBlur)             \
  X(opticalFlow)                 \
  X(remap)                       \
  X(project)                     \
  X(deproject)                   \
  X(reproject)                   \
  X(convert)
