// The plugin libgststrand.so: strandfrangi and strandflow.
#include <gst/gst.h>

#include "strand/version.hpp"
#include "strand_flow_element.hpp"
#include "strand_frangi_element.hpp"

GST_DEBUG_CATEGORY(strand_gst_debug);

static gboolean plugin_init(GstPlugin* plugin) {
  GST_DEBUG_CATEGORY_INIT(strand_gst_debug, "strand", 0, "Strand elements (strandfrangi, strandflow)");
  gboolean ok = FALSE;
  ok |= GST_ELEMENT_REGISTER(strandfrangi, plugin);
  ok |= GST_ELEMENT_REGISTER(strandflow, plugin);
  return ok;
}

GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, strand,
                  "Strand: Frangi vesselness and optical flow on cpu, Vulkan or OpenCL", plugin_init,
                  STRAND_VERSION_STRING, "unknown", GST_PACKAGE_NAME, GST_PACKAGE_ORIGIN)
