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
#include "strand/geometry/projection.hpp"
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

Eigen::Vector3d rowOf(const py::detail::unchecked_reference<double, 2>& a, py::ssize_t i) {
  return {a(i, 0), a(i, 1), a(i, 2)};
}

// Curve samples and their (t, n, b) frames, N x 3 each.
struct FrameArrays {
  Points point, tangent, normal, binormal;
  py::ssize_t size() const { return point.shape(0); }
};
FrameArrays frameArraysOf(const py::array& p, const py::array& t, const py::array& n, const py::array& b) {
  FrameArrays f{pointsOf(p, 3, "points"), pointsOf(t, 3, "tangents"), pointsOf(n, 3, "normals"),
                pointsOf(b, 3, "binormals")};
  for (const Points* a : {&f.tangent, &f.normal, &f.binormal})
    require(a->shape(0) == f.size(), ErrorCode::InvalidArgument, "curve frames",
            "points, tangents, normals and binormals must have the same number of rows");
  return f;
}

py::dict projectFrames(const StereoRig& rig, const py::array& p, const py::array& t, const py::array& n,
                       const py::array& b) {
  const FrameArrays f = frameArraysOf(p, t, n, b);
  const py::ssize_t N = f.size();
  struct Side {
    py::array_t<double> pixel, jacobian, depth, tangent, normal, binormal;
  };
  const auto makeSide = [N] {
    return Side{py::array_t<double>({N, py::ssize_t{2}}),
                py::array_t<double>({N, py::ssize_t{2}, py::ssize_t{3}}),
                py::array_t<double>({N}),
                py::array_t<double>({N, py::ssize_t{2}}),
                py::array_t<double>({N, py::ssize_t{2}}),
                py::array_t<double>({N, py::ssize_t{2}})};
  };
  Side sides[2] = {makeSide(), makeSide()};
  auto P = f.point.unchecked<2>();
  auto T = f.tangent.unchecked<2>();
  auto Nm = f.normal.unchecked<2>();
  auto B = f.binormal.unchecked<2>();
  struct Out {
    py::detail::unchecked_mutable_reference<double, 2> pixel;
    py::detail::unchecked_mutable_reference<double, 3> jacobian;
    py::detail::unchecked_mutable_reference<double, 1> depth;
    py::detail::unchecked_mutable_reference<double, 2> tangent, normal, binormal;
  };
  Out out[2] = {{sides[0].pixel.mutable_unchecked<2>(), sides[0].jacobian.mutable_unchecked<3>(),
                 sides[0].depth.mutable_unchecked<1>(), sides[0].tangent.mutable_unchecked<2>(),
                 sides[0].normal.mutable_unchecked<2>(), sides[0].binormal.mutable_unchecked<2>()},
                {sides[1].pixel.mutable_unchecked<2>(), sides[1].jacobian.mutable_unchecked<3>(),
                 sides[1].depth.mutable_unchecked<1>(), sides[1].tangent.mutable_unchecked<2>(),
                 sides[1].normal.mutable_unchecked<2>(), sides[1].binormal.mutable_unchecked<2>()}};
  {
    py::gil_scoped_release release;
    forEachSample(N, "curve frame", [&](py::ssize_t i) {
      const geometry::CurveFrame frame{rowOf(P, i), rowOf(T, i), rowOf(Nm, i), rowOf(B, i)};
      const geometry::StereoFrameProjection s = geometry::projectStereo(rig, frame);
      const geometry::FrameProjection* views[2] = {&s.left, &s.right};
      for (int v = 0; v < 2; ++v) {
        const geometry::FrameProjection& fp = *views[v];
        Out& o = out[v];
        for (int k = 0; k < 2; ++k) {
          o.pixel(i, k) = fp.pixel[k];
          o.tangent(i, k) = fp.tangent[k];
          o.normal(i, k) = fp.normal[k];
          o.binormal(i, k) = fp.binormal[k];
          for (int c = 0; c < 3; ++c) o.jacobian(i, k, c) = fp.jacobian(k, c);
        }
        o.depth(i) = fp.depth;
      }
    });
  }
  py::dict d;
  const char* names[2] = {"left", "right"};
  for (int v = 0; v < 2; ++v) {
    py::dict side;
    side["pixel"] = sides[v].pixel;
    side["jacobian"] = sides[v].jacobian;
    side["depth"] = sides[v].depth;
    side["tangent"] = sides[v].tangent;
    side["normal"] = sides[v].normal;
    side["binormal"] = sides[v].binormal;
    d[names[v]] = side;
  }
  return d;
}

py::array deprojectFrames(const StereoRig& rig, const py::array& p, const py::array& t, const py::array& n,
                          const py::array& b, const py::array& dLeft, const py::array& dRight) {
  const FrameArrays f = frameArraysOf(p, t, n, b);
  Points dl = pointsOf(dLeft, 2, "left_displacements"), dr = pointsOf(dRight, 2, "right_displacements");
  require(dl.shape(0) == f.size() && dr.shape(0) == f.size(), ErrorCode::InvalidArgument, "deproject",
          "one left and one right displacement per curve frame");
  const py::ssize_t N = f.size();
  py::array_t<double> out({N, py::ssize_t{3}});
  auto P = f.point.unchecked<2>();
  auto T = f.tangent.unchecked<2>();
  auto Nm = f.normal.unchecked<2>();
  auto B = f.binormal.unchecked<2>();
  auto L = dl.unchecked<2>();
  auto R = dr.unchecked<2>();
  auto o = out.mutable_unchecked<2>();
  {
    py::gil_scoped_release release;
    forEachSample(N, "curve frame", [&](py::ssize_t i) {
      const geometry::CurveFrame frame{rowOf(P, i), rowOf(T, i), rowOf(Nm, i), rowOf(B, i)};
      const geometry::Deprojection d = geometry::deproject(rig, frame, Eigen::Vector2d(L(i, 0), L(i, 1)),
                                                           Eigen::Vector2d(R(i, 0), R(i, 1)));
      for (int c = 0; c < 3; ++c) o(i, c) = d.displacement[c];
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
           "then Levenberg-Marquardt on the reprojection error, distortion included).")
      .def("project_frames", &projectFrames, py::arg("points"), py::arg("tangents"), py::arg("normals"),
           py::arg("binormals"),
           "Projects N curve samples with their (t, n, b) frames (N x 3 each) into both views (Jackson 2016, "
           "3.6.5): {'left': {...}, 'right': {...}}, each with 'pixel' N x 2, 'jacobian' N x 2 x 3 (d(u, v) "
           "/ dX), "
           "'depth' N and the projected basis 'tangent', 'normal', 'binormal' N x 2.")
      .def(
          "deproject", &deprojectFrames, py::arg("points"), py::arg("tangents"), py::arg("normals"),
          py::arg("binormals"), py::arg("left_displacements"), py::arg("right_displacements"),
          "The least-squares 3-D displacement (N x 3) of each curve sample from its 2-D displacements in the "
          "two views (N x 2 each), Eq. 3.16 on the frame's basis.");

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
