// NumPy arrays in and out of the engine, without copies where the layout
// allows (docs/embedding.md, "Python", "No copies"):
//  - in: an ImageView straight on the array's buffer when each row's pixels
//    are contiguous (any positive row stride); otherwise a C-contiguous copy;
//  - out: an array whose base is a capsule owning the engine's Image.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "strand/image.hpp"
#include "strand/image_view.hpp"

namespace strand::python {

struct ArrayView {
  ImageView view;
  pybind11::array array;  // what view.data points into: the caller's array, or the copy
  bool copied = false;
};

// uint8, uint16 or float32; 2-D grey, or HxWxC with C = 1 (grey), 3 or 4.
// `layout` names the channel order of a colour array ("rgb", "bgr", "rgba",
// "bgra"; empty: rgb / rgba). Throws InvalidImage naming `what` otherwise.
ArrayView viewOfArray(const pybind11::array& array, const std::string& what, const std::string& layout = "");

// The engine's 1-channel float input: toGreyImage of the view.
Image greyImageOf(const pybind11::array& array, const std::string& what, const std::string& layout = "");

// A float32 HxWxC (or HxW for 1 channel) array with `channels` channels,
// copied into an Image, for the engine's multi-channel ports (a direction
// field). Throws InvalidImage naming `what` otherwise.
Image imageOfArray(const pybind11::array& array, int channels, const std::string& what);

// HxW (1 channel) or HxWxC float32, a view of the Image it takes over.
pybind11::array arrayOf(Image&& image);

}  // namespace strand::python
