#include "arrays.hpp"

#include <cstring>
#include <memory>
#include <utility>

#include "bindings.hpp"
#include "strand/error.hpp"

namespace py = pybind11;

namespace strand::python {
namespace {

constexpr const char* kCapsuleName = "strand.Image";

std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string dtypeText(const py::array& a) {
  return py::str(a.dtype()).cast<std::string>();
}

PixelType pixelTypeOf(const py::array& a, const std::string& what) {
  if (py::isinstance<py::array_t<std::uint8_t>>(a)) return PixelType::U8;
  if (py::isinstance<py::array_t<std::uint16_t>>(a)) return PixelType::U16;
  if (py::isinstance<py::array_t<float>>(a)) return PixelType::F32;
  throw Error(
      ErrorCode::InvalidImage, what,
      "dtype " + dtypeText(a) + " is not supported: uint8, uint16 or float32 (e.g. a.astype(np.float32))");
}

PixelLayout layoutOf(int channels, const std::string& layout, const std::string& what) {
  if (channels == 1) {
    require(layout.empty() || layout == "grey", ErrorCode::InvalidImage, what,
            "a 1-channel array is grey, not layout '" + layout + "'");
    return PixelLayout::Grey;
  }
  const std::string name = layout.empty() ? (channels == 3 ? "rgb" : "rgba") : layout;
  if (channels == 3 && name == "rgb") return PixelLayout::RGB;
  if (channels == 3 && name == "bgr") return PixelLayout::BGR;
  if (channels == 4 && name == "rgba") return PixelLayout::RGBA;
  if (channels == 4 && name == "bgra") return PixelLayout::BGRA;
  throw Error(ErrorCode::InvalidImage, what,
              "layout '" + name + "' does not fit " + std::to_string(channels) +
                  " channels (3: rgb, bgr; 4: rgba, bgra)");
}

// True when each row's samples are contiguous and rows are a positive,
// sample-aligned stride apart: what an ImageView can describe.
bool viewable(const py::array& a, int width, int height, int channels) {
  const py::ssize_t item = a.itemsize();
  if (!a.attr("flags").attr("aligned").cast<bool>()) return false;
  if (a.ndim() == 3 && channels > 1 && a.strides(2) != item) return false;
  if (width > 1 && a.strides(1) != item * channels) return false;
  if (height > 1 && (a.strides(0) < item * channels * width || a.strides(0) % item != 0)) return false;
  return true;
}

}  // namespace

ArrayView viewOfArray(const py::array& array, const std::string& what, const std::string& layout) {
  const PixelType type = pixelTypeOf(array, what);
  require(array.ndim() == 2 || array.ndim() == 3, ErrorCode::InvalidImage, what,
          "shape " + shapeText(array) + " is not an image: expected HxW (grey) or HxWxC with C = 1, 3 or 4");
  const int channels = array.ndim() == 2 ? 1 : static_cast<int>(array.shape(2));
  require(channels == 1 || channels == 3 || channels == 4, ErrorCode::InvalidImage, what,
          "shape " + shapeText(array) + " has " + std::to_string(channels) + " channels: expected 1, 3 or 4");
  require(array.shape(0) > 0 && array.shape(1) > 0, ErrorCode::InvalidImage, what,
          "shape " + shapeText(array) + " is empty");
  const int height = static_cast<int>(array.shape(0));
  const int width = static_cast<int>(array.shape(1));

  ArrayView out;
  out.array = array;
  if (!viewable(array, width, height, channels)) {
    // Strided pixels (a[:, ::2]), negative strides, Fortran order: one copy.
    out.array = py::array::ensure(array, py::array::c_style | py::array::forcecast);
    out.copied = true;
  }
  out.view.data = out.array.data();
  out.view.width = width;
  out.view.height = height;
  out.view.type = type;
  out.view.layout = layoutOf(channels, layout, what);
  out.view.strideBytes = height > 1 ? static_cast<std::size_t>(out.array.strides(0)) : 0;
  validateImageView(out.view, what);
  return out;
}

Image greyImageOf(const py::array& array, const std::string& what, const std::string& layout) {
  ArrayView v = viewOfArray(array, what, layout);
  return toGreyImage(v.view, what);
}

Image imageOfArray(const py::array& array, int channels, const std::string& what) {
  if (channels == 1) return greyImageOf(array, what);
  require(py::isinstance<py::array_t<float>>(array), ErrorCode::InvalidImage, what,
          "dtype " + dtypeText(array) + " is not supported here: float32");
  require(array.ndim() == 3 && array.shape(2) == channels && array.shape(0) > 0 && array.shape(1) > 0,
          ErrorCode::InvalidImage, what,
          "shape " + shapeText(array) + ": expected HxWx" + std::to_string(channels));
  auto dense = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array);
  Image image(static_cast<int>(array.shape(1)), static_cast<int>(array.shape(0)), channels);
  std::memcpy(image.data(), dense.data(), image.bytes());
  return image;
}

py::array arrayOf(Image&& image) {
  auto owned = std::make_unique<Image>(std::move(image));
  const Image& img = *owned;
  const auto w = static_cast<py::ssize_t>(img.width());
  const auto h = static_cast<py::ssize_t>(img.height());
  const auto c = static_cast<py::ssize_t>(img.channels());
  const auto item = static_cast<py::ssize_t>(sizeof(float));
  py::capsule capsule(owned.get(), kCapsuleName, [](PyObject* o) {
    std::unique_ptr<Image> drop(static_cast<Image*>(PyCapsule_GetPointer(o, kCapsuleName)));
  });
  owned.release();  // the capsule owns it now
  if (c == 1) return py::array_t<float>({h, w}, {w * item, item}, img.data(), capsule);
  return py::array_t<float>({h, w, c}, {w * c * item, c * item, item}, img.data(), capsule);
}

void bindArrays(py::module_& m) {
  // Probes for the no-copy tests (tests/python/test_arrays.py); not API.
  m.def(
      "_view_of",
      [](const py::array& a, const std::string& layout) {
        ArrayView v = viewOfArray(a, "array", layout);
        py::dict d;
        d["data"] = reinterpret_cast<std::uintptr_t>(v.view.data);
        d["stride"] = v.view.stride();
        d["width"] = v.view.width;
        d["height"] = v.view.height;
        d["type"] = toString(v.view.type);
        d["layout"] = toString(v.view.layout);
        d["copied"] = v.copied;
        return d;
      },
      py::arg("array"), py::arg("layout") = "",
      "How the module sees an input array: the ImageView's data pointer, stride, type and layout, and "
      "whether it had to copy.");
  m.def(
      "_owned_image_data",
      [](const py::capsule& c) {
        require(std::string(c.name() ? c.name() : "") == kCapsuleName, ErrorCode::InvalidArgument,
                "_owned_image_data", "not a capsule of a strand output array");
        return reinterpret_cast<std::uintptr_t>(c.get_pointer<Image>()->data());
      },
      py::arg("capsule"), "The data pointer of the engine Image an output array's base capsule owns.");
  m.def(
      "_test_image", [](int w, int h, int c) { return arrayOf(Image(w, h, c, 0.5f)); }, py::arg("width"),
      py::arg("height"), py::arg("channels"), "An engine Image of 0.5 handed out as an array (tests).");
}

}  // namespace strand::python
