// What both elements do with a sink event before GstBaseTransform sees it:
// EOS, a new stream or segment, a gap, and a caps change push the frames
// still in flight first (with the old caps), so that they stay in order with
// the event; FLUSH_STOP drops them. Other events (tags, custom) pass the held
// frames. Returns true when the stream starts over, so an element can also
// forget its own per-stream state (strandflow's previous frame).
#pragma once

#include <gst/base/gstbasetransform.h>

#include "frame_stream.hpp"

namespace strand::gst {

bool handleSinkEvent(GstBaseTransform* element, FrameStream& stream, GstEvent* event);

}  // namespace strand::gst
