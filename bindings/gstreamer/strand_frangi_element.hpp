// strandfrangi: Frangi vesselness of each video frame on a Strand backend,
// out as a float stream (video/x-strand-float, format=GRAY32F) or drawn
// over the input (output=overlay). docs/embedding.md, "GStreamer".
#pragma once

#include <gst/base/gstbasetransform.h>
#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_STRAND_FRANGI (gst_strand_frangi_get_type())
G_DECLARE_FINAL_TYPE(GstStrandFrangi, gst_strand_frangi, GST, STRAND_FRANGI, GstBaseTransform)

GST_ELEMENT_REGISTER_DECLARE(strandfrangi);

G_END_DECLS
