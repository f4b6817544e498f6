// Property values the elements check before they build a pipeline.
#pragma once

#include <gst/gst.h>

#include <string>
#include <vector>

namespace strand::gst {

// "1,2,3" -> {1, 2, 3}. Throws InvalidArgument naming `sigmas` and the text
// for anything that is not a comma-separated list of numbers.
std::vector<float> parseSigmas(const std::string& text);

// False, with a warning, when a property marked GST_PARAM_MUTABLE_READY is
// set while the element is PAUSED or PLAYING: the pipeline is built at
// negotiation, so such a change would silently not apply.
bool settableNow(GstElement* element, GParamSpec* pspec);

}  // namespace strand::gst
