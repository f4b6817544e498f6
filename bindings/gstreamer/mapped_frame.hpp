// RAII over gst_video_frame_map / gst_video_frame_unmap.
#pragma once

#include <gst/video/video.h>

#include "strand/error.hpp"

namespace strand::gst {

class MappedFrame {
 public:
  // Throws InvalidImage (naming `what`) when the buffer cannot be mapped,
  // e.g. when it is smaller than the caps say.
  MappedFrame(const GstVideoInfo& info, GstBuffer* buffer, GstMapFlags flags, const char* what) {
    require(gst_video_frame_map(&frame_, &info, buffer, flags) == TRUE, ErrorCode::InvalidImage, what,
            "cannot map the buffer as the negotiated video format (too small?)");
  }
  ~MappedFrame() { gst_video_frame_unmap(&frame_); }
  MappedFrame(const MappedFrame&) = delete;
  MappedFrame& operator=(const MappedFrame&) = delete;

  GstVideoFrame& frame() { return frame_; }

 private:
  GstVideoFrame frame_{};
};

}  // namespace strand::gst
