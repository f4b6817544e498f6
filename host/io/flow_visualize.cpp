#include "strand/io/flow_visualize.hpp"

#include "strand/flow_colour.hpp"

namespace strand::io {

cv::Mat flowColourWheel(const Image& flow, float maxMagnitude) {
  cv::Mat out(flow.height(), flow.width(), CV_8UC3);
  drawFlowColourWheel(flow, maxMagnitude, ColourOrder::Bgr, 3, out.data, out.step[0]);
  return out;
}

}  // namespace strand::io
