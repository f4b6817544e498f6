#include "sink_events.hpp"

namespace strand::gst {

bool handleSinkEvent(GstBaseTransform* element, FrameStream& stream, GstEvent* event) {
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_EOS:
    case GST_EVENT_STREAM_START:
    case GST_EVENT_SEGMENT:
      // The held frames belong before the new stream or segment (their
      // running time is the old segment's).
      stream.drain();
      return true;
    case GST_EVENT_GAP:
    case GST_EVENT_SEGMENT_DONE:
      stream.drain();
      return false;
    case GST_EVENT_FLUSH_STOP:
      stream.discard();
      return true;
    case GST_EVENT_CAPS: {
      GstCaps* caps = nullptr;
      gst_event_parse_caps(event, &caps);
      GstCaps* current = gst_pad_get_current_caps(GST_BASE_TRANSFORM_SINK_PAD(element));
      const bool changed = current && !gst_caps_is_equal(current, caps);
      if (current) gst_caps_unref(current);
      if (changed) stream.drain();
      return changed;
    }
    default:
      return false;
  }
}

}  // namespace strand::gst
