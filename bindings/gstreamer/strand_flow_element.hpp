// strandflow: dense optical flow (Brox 2004) between consecutive video
// frames on a Strand backend, out as the Middlebury colour wheel (RGBx /
// BGRx) or as the vectors (video/x-strand-float, format=UV32F).
// docs/embedding.md, "GStreamer".
#pragma once

#include <gst/base/gstbasetransform.h>
#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_STRAND_FLOW (gst_strand_flow_get_type())
G_DECLARE_FINAL_TYPE(GstStrandFlow, gst_strand_flow, GST, STRAND_FLOW, GstBaseTransform)

GST_ELEMENT_REGISTER_DECLARE(strandflow);

G_END_DECLS
