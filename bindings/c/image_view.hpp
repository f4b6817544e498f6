// A C strand_image_view as the engine's strand::ImageView (same memory, no
// copy). Enum values outside the C enums are left for validateImageView()
// to reject with a message naming them.
#pragma once

#include "strand.h"
#include "strand/image_view.hpp"

namespace strand::capi {

ImageView toEngine(const strand_image_view& view);

}  // namespace strand::capi
