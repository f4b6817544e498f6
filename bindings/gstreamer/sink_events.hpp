// What both elements do with a sink event before GstBaseTransform sees it:
// EOS and a caps change push the frames still in flight (with the old caps);
// FLUSH_STOP drops them. Returns true when the in-flight state was reset,
// so an element can also forget its own per-stream state (strandflow's
// previous frame).
#pragma once

#include <gst/base/gstbasetransform.h>

#include "frame_stream.hpp"

namespace strand::gst {

bool handleSinkEvent(GstBaseTransform* element, FrameStream& stream, GstEvent* event);

}  // namespace strand::gst
