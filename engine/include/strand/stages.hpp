// Every stage the engine ships, as pipeline operators: the factories with
// their Params, and the registry (name, parameters, benchmarks) that lists
// them all (stage_registry.hpp).
#pragma once

#include "strand/convert.hpp"
#include "strand/directional_blur.hpp"
#include "strand/frangi.hpp"
#include "strand/optical_flow.hpp"
#include "strand/projection.hpp"
#include "strand/remap.hpp"
#include "strand/reproject.hpp"
#include "strand/stage_registry.hpp"
