// The stereo rig: calibration files (OpenCV YAML, rig_io.hpp), projection of
// 3-D points into both views and triangulation of matched pixels, in the
// left-camera frame.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "bindings.hpp"
#include "strand/error.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/geometry/rig_io.hpp"
#include "strand/geometry/triangulation.hpp"

namespace py = pybind11;

namespace strand::python {
namespace {

using geometry::Intrinsics;
using geometry::StereoRig;
using Points = py::array_t<double, py::array::c_style | py::array::forcecast>;

// N x `columns` float64 (a copy only when the array is not already that).
Points pointsOf(const py::array& a, int columns, const std::string& what) {
  Points p = Points::ensure(a);
  require(p && p.ndim() == 2 && p.shape(1) == columns, ErrorCode::InvalidArgument, what,
          "expected an N x " + std::to_string(columns) + " array of numbers");
  return p;
}

// Rethrows an engine error of sample i with the sample's index in its context.
template <class F>
void forEachSample(py::ssize_t n, const std::string& what, F&& f) {
  for (py::ssize_t i = 0; i < n; ++i) {
    try {
      f(i);
    } catch (const Error& e) {
      throw Error(e.code(), what + " " + std::to_string(i), e.what());
    }
  }
}

py::tuple project(const StereoRig& rig, const py::array& points) {
  Points X = pointsOf(points, 3, "project points");
  const py::ssize_t n = X.shape(0);
  py::array_t<double> left({n, py::ssize_t{2}}), right({n, py::ssize_t{2}});
  auto x = X.unchecked<2>();
  auto l = left.mutable_unchecked<2>();
  auto r = right.mutable_unchecked<2>();
  {
    py::gil_scoped_release release;
    const geometry::View lv = geometry::leftView(rig), rv = geometry::rightView(rig);
    forEachSample(n, "point", [&](py::ssize_t i) {
      const Eigen::Vector3d p(x(i, 0), x(i, 1), x(i, 2));
      const Eigen::Vector2d a = geometry::projectPixel(lv, p), b = geometry::projectPixel(rv, p);
      l(i, 0) = a.x(), l(i, 1) = a.y(), r(i, 0) = b.x(), r(i, 1) = b.y();
    });
  }
  return py::make_tuple(left, right);
}

py::array triangulate(const StereoRig& rig, const py::array& uvLeft, const py::array& uvRight) {
  Points a = pointsOf(uvLeft, 2, "triangulate uv_left");
  Points b = pointsOf(uvRight, 2, "triangulate uv_right");
  require(a.shape(0) == b.shape(0), ErrorCode::InvalidArgument, "triangulate",
          "uv_left has " + std::to_string(a.shape(0)) + " pixels, uv_right " + std::to_string(b.shape(0)));
  const py::ssize_t n = a.shape(0);
  py::array_t<double> out({n, py::ssize_t{3}});
  auto ua = a.unchecked<2>();
  auto ub = b.unchecked<2>();
  auto o = out.mutable_unchecked<2>();
  {
    py::gil_scoped_release release;
    forEachSample(n, "pixel pair", [&](py::ssize_t i) {
      const geometry::TriangulatedPoint t = geometry::triangulate(rig, Eigen::Vector2d(ua(i, 0), ua(i, 1)),
                                                                  Eigen::Vector2d(ub(i, 0), ub(i, 1)));
      o(i, 0) = t.X.x(), o(i, 1) = t.X.y(), o(i, 2) = t.X.z();
    });
  }
  return out;
}

}  // namespace

void bindGeometry(py::module_& m) {
  py::class_<Intrinsics>(m, "Camera", "A pinhole camera with OpenCV's distortion (k1, k2, p1, p2, k3).")
      .def(py::init(
               [](const Eigen::Matrix3d& K, const std::array<double, 5>& distortion, int width, int height) {
                 Intrinsics c{K, distortion, width, height};
                 geometry::validateIntrinsics(c, "Camera");
                 require(width > 0 && height > 0, ErrorCode::InvalidArgument, "Camera",
                         "width and height must be positive, got " + std::to_string(width) + "x" +
                             std::to_string(height));
                 return c;
               }),
           py::arg("K"), py::arg("distortion") = std::array<double, 5>{0, 0, 0, 0, 0}, py::kw_only(),
           py::arg("width"), py::arg("height"))
      .def_readonly("K", &Intrinsics::K)
      .def_readonly("distortion", &Intrinsics::distortion)
      .def_readonly("width", &Intrinsics::width)
      .def_readonly("height", &Intrinsics::height);

  py::class_<StereoRig>(m, "StereoRig",
                        "Two calibrated cameras; R, T map left-camera coordinates into the right camera "
                        "(x_right = R x_left + T, OpenCV stereoCalibrate's convention). Points are in the "
                        "left-camera frame, in the calibration target's units.")
      .def(py::init([](const Intrinsics& left, const Intrinsics& right, const Eigen::Matrix3d& R,
                       const Eigen::Vector3d& T) {
             StereoRig rig;
             rig.left = left;
             rig.right = right;
             rig.rightFromLeft = {R, T};
             geometry::validateRig(rig);
             geometry::updateEpipolar(rig);
             return rig;
           }),
           py::arg("left"), py::arg("right"), py::arg("R"), py::arg("T"))
      .def_readonly("left", &StereoRig::left)
      .def_readonly("right", &StereoRig::right)
      .def_property_readonly("R", [](const StereoRig& r) { return r.rightFromLeft.R; })
      .def_property_readonly("T", [](const StereoRig& r) { return r.rightFromLeft.t; })
      .def_readonly("E", &StereoRig::E)
      .def_readonly("F", &StereoRig::F)
      .def_readonly("R1", &StereoRig::R1)
      .def_readonly("R2", &StereoRig::R2)
      .def_readonly("P1", &StereoRig::P1)
      .def_readonly("P2", &StereoRig::P2)
      .def_readonly("Q", &StereoRig::Q)
      .def("project", &project, py::arg("points"),
           "Projects N x 3 points (left-camera frame) into both views, distortion included: (uv_left, "
           "uv_right), each N x 2 pixels. A point not in front of a camera is an InvalidArgument naming it.")
      .def("triangulate", &triangulate, py::arg("uv_left"), py::arg("uv_right"),
           "Triangulates N matched pixel pairs (N x 2 each): N x 3 points in the left-camera frame (DLT, "
           "then Levenberg-Marquardt on the reprojection error, distortion included).");

  m.def(
      "read_rig", [](const std::string& path) { return geometry::readRig(path); }, py::arg("path"),
      "Reads a stereo calibration file (OpenCV YAML: K1, D1, K2, D2, R, T, ...); IoError naming the field.");
  m.def(
      "write_rig", [](const std::string& path, const StereoRig& rig) { geometry::writeRig(path, rig); },
      py::arg("path"), py::arg("rig"));
  m.def(
      "read_camera", [](const std::string& path) { return geometry::readCamera(path); }, py::arg("path"),
      "Reads one camera (K and D, or a rig file's K1 and D1).");
  m.def(
      "write_camera", [](const std::string& path, const Intrinsics& c) { geometry::writeCamera(path, c); },
      py::arg("path"), py::arg("camera"));
}

}  // namespace strand::python
