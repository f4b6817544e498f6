// The GEnum types of the elements' enum properties, so that gst-inspect-1.0
// lists their values and gst-launch-1.0 takes them by nick.
#pragma once

#include <glib-object.h>

namespace strand::gst {

// Values are strand::BackendKind's.
GType backendEnumType();  // cpu | vulkan | opencl
// Values are strand::Polarity's.
GType polarityEnumType();  // bright | dark

enum class FrangiBlur { None, Sign, Tensor };
GType frangiBlurEnumType();  // none | sign | tensor

enum class FrangiOutput { Vesselness, Overlay };
GType frangiOutputEnumType();  // vesselness | overlay

enum class FlowOutput { Wheel, Vectors };
GType flowOutputEnumType();  // wheel | vectors

}  // namespace strand::gst
