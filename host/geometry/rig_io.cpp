#include "strand/geometry/rig_io.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <string>
#include <vector>

#include "strand/error.hpp"
#include "strand/geometry/camera_model.hpp"
#include "strand/io/checked_file.hpp"
#include "strand/io/image_header.hpp"

namespace strand::geometry {
namespace {

// The largest rows or cols a calibration matrix may declare: P1 is 3x4, Q
// 4x4, D at most 14 coefficients. OpenCV allocates rows x cols before it
// reads `data`, so a huge declared size (found by fuzzing, tests/fuzz) must
// be refused first.
constexpr int kMaxMatrixSide = 16;

// One open file being read; every failure names the file and the field.
class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path) {
    // Regular files only, a size cap and a nesting limit before the parser.
    fs_ = io::openFileStorageForReading(path);
    // FileStorage accepts some non-YAML text as an empty document.
    require(!fs_.root().empty() && fs_.root().isMap(), ErrorCode::Io, path,
            "malformed calibration file: no top-level map of fields");
  }

  bool has(const std::string& name) const { return !fs_[name].empty() && !fs_[name].isNone(); }

  [[noreturn]] void fail(const std::string& name, const std::string& why) const {
    throw Error(ErrorCode::Io, path_, "field '" + name + "': " + why);
  }

  cv::Mat mat(const std::string& name) const {
    const cv::FileNode node = fs_[name];
    if (node.empty() || node.isNone()) fail(name, "missing");
    cv::Mat m;
    try {
      if (!node.isMap()) fail(name, "not a matrix (expected !!opencv-matrix with rows, cols, dt, data)");
      for (const char* side : {"rows", "cols"}) {
        const cv::FileNode n = node[side];
        if (!n.isInt()) fail(name, std::string(side) + " is not an integer");
        if (const int v = static_cast<int>(n); v < 1 || v > kMaxMatrixSide) {
          fail(name, std::string(side) + " = " + std::to_string(v) + ", not in 1.." +
                         std::to_string(kMaxMatrixSide));
        }
      }
      node >> m;
    } catch (const cv::Exception& e) {
      fail(name, std::string("not a readable matrix: ") + e.err);
    }
    if (m.empty()) fail(name, "not a matrix or empty");
    if (m.channels() != 1) fail(name, "matrix must have one channel");
    cv::Mat d;
    m.convertTo(d, CV_64F);
    for (int r = 0; r < d.rows; ++r)
      for (int c = 0; c < d.cols; ++c)
        if (!std::isfinite(d.at<double>(r, c))) fail(name, "contains a non-finite value");
    return d;
  }

  template <int R, int C>
  Eigen::Matrix<double, R, C> fixed(const std::string& name) const {
    const cv::Mat m = mat(name);
    const bool vector =
        (R == 1 || C == 1) && m.total() == static_cast<std::size_t>(R * C) && (m.rows == 1 || m.cols == 1);
    if (!(m.rows == R && m.cols == C) && !vector) {
      fail(name, "expected " + std::to_string(R) + "x" + std::to_string(C) + ", got " +
                     std::to_string(m.rows) + "x" + std::to_string(m.cols));
    }
    Eigen::Matrix<double, R, C> out;
    for (int i = 0; i < R * C; ++i) out(i / C, i % C) = m.at<double>(static_cast<int>(i));
    return out;
  }

  std::array<double, 5> distortion(const std::string& name) const {
    const cv::Mat m = mat(name);
    if (m.rows != 1 && m.cols != 1) fail(name, "expected a 1xN or Nx1 vector of distortion coefficients");
    const int n = static_cast<int>(m.total());
    if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
      fail(name, "expected 4, 5, 8, 12 or 14 coefficients, got " + std::to_string(n));
    std::array<double, 5> d{0, 0, 0, 0, 0};
    for (int i = 0; i < std::min(n, 5); ++i) d[static_cast<std::size_t>(i)] = m.at<double>(i);
    for (int i = 5; i < n; ++i) {
      if (m.at<double>(i) != 0)
        fail(name, "coefficient " + std::to_string(i) +
                       " is non-zero: only k1, k2, p1, p2, k3 are supported (no rational, thin-prism or tilt "
                       "terms)");
    }
    return d;
  }

  double real(const std::string& name) const {
    const cv::FileNode node = fs_[name];
    if (node.empty() || node.isNone()) fail(name, "missing");
    if (!node.isReal() && !node.isInt()) fail(name, "not a number");
    const double v = static_cast<double>(node);
    if (!std::isfinite(v)) fail(name, "not finite");
    return v;
  }

  int integer(const std::string& name) const {
    const cv::FileNode node = fs_[name];
    if (node.empty() || node.isNone()) fail(name, "missing");
    if (!node.isInt()) fail(name, "not an integer");
    return static_cast<int>(node);
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  cv::FileStorage fs_;
};

Intrinsics readIntrinsics(const Reader& in, const std::string& kName, const std::string& dName) {
  Intrinsics c;
  c.K = in.fixed<3, 3>(kName);
  c.distortion = in.distortion(dName);
  c.width = in.integer("image_width");
  c.height = in.integer("image_height");
  if (c.width <= 0 || c.height <= 0) in.fail("image_width", "image size must be positive");
  // Maps and frames of this size are allocated later: the pixel cap now.
  io::requireWithinPixelCap(static_cast<std::uint64_t>(c.width), static_cast<std::uint64_t>(c.height),
                            in.path() + ": image_width x image_height");
  try {
    validateIntrinsics(c, kName);
  } catch (const Error& e) {
    in.fail(kName, e.what());
  }
  return c;
}

template <typename M>
cv::Mat toCv(const M& m) {
  cv::Mat out;
  cv::eigen2cv(Eigen::MatrixXd(m), out);
  return out;
}

cv::Mat distortionMat(const std::array<double, 5>& d) {
  return cv::Mat(1, 5, CV_64F, const_cast<double*>(d.data())).clone();
}

}  // namespace

void writeRig(const std::string& path, const StereoRig& rig) {
  require(rig.left.width == rig.right.width && rig.left.height == rig.right.height,
          ErrorCode::InvalidArgument, path,
          "left and right image sizes differ; a rig file holds one image size");
  require(rig.left.width > 0 && rig.left.height > 0, ErrorCode::InvalidArgument, path,
          "image size is not set (readRig needs it)");
  cv::FileStorage fs = io::openFileStorageForWriting(path);
  fs << "image_width" << rig.left.width << "image_height" << rig.left.height;
  fs << "K1" << toCv(rig.left.K) << "D1" << distortionMat(rig.left.distortion);
  fs << "K2" << toCv(rig.right.K) << "D2" << distortionMat(rig.right.distortion);
  fs << "R" << toCv(rig.rightFromLeft.R) << "T" << toCv(rig.rightFromLeft.t);
  fs << "E" << toCv(rig.E) << "F" << toCv(rig.F);
  fs << "R1" << toCv(rig.R1) << "R2" << toCv(rig.R2) << "P1" << toCv(rig.P1) << "P2" << toCv(rig.P2);
  fs << "Q" << toCv(rig.Q);
  io::commitFileStorage(path, fs);
}

StereoRig readRig(const std::string& path) {
  const Reader in(path);
  StereoRig rig;
  rig.left = readIntrinsics(in, "K1", "D1");
  rig.right = readIntrinsics(in, "K2", "D2");
  rig.rightFromLeft.R = in.fixed<3, 3>("R");
  rig.rightFromLeft.t = in.fixed<3, 1>("T");
  try {
    validatePose(rig.rightFromLeft, false, "R");
  } catch (const Error& e) {
    in.fail("R", e.what());
  }
  if (!(rig.rightFromLeft.t.norm() > 0)) in.fail("T", "zero baseline: the cameras coincide");
  rig.E = in.fixed<3, 3>("E");
  rig.F = in.fixed<3, 3>("F");
  if (!(rig.F.norm() > 0)) in.fail("F", "zero matrix");
  if (!(rig.E.norm() > 0)) in.fail("E", "zero matrix");
  rig.R1 = in.fixed<3, 3>("R1");
  rig.R2 = in.fixed<3, 3>("R2");
  rig.P1 = in.fixed<3, 4>("P1");
  rig.P2 = in.fixed<3, 4>("P2");
  rig.Q = in.fixed<4, 4>("Q");
  return rig;
}

void writeCamera(const std::string& path, const Intrinsics& camera) {
  require(camera.width > 0 && camera.height > 0, ErrorCode::InvalidArgument, path,
          "image size is not set (readCamera needs it)");
  cv::FileStorage fs = io::openFileStorageForWriting(path);
  fs << "image_width" << camera.width << "image_height" << camera.height;
  fs << "K" << toCv(camera.K) << "D" << distortionMat(camera.distortion);
  io::commitFileStorage(path, fs);
}

Intrinsics readCamera(const std::string& path) {
  const Reader in(path);
  for (const auto& [k, d] :
       {std::pair{"K", "D"}, std::pair{"camera_matrix", "distortion_coefficients"}, std::pair{"K1", "D1"}}) {
    if (in.has(k)) return readIntrinsics(in, k, d);
  }
  in.fail("K", "missing (also looked for camera_matrix and K1)");
}

void writeMirror(const std::string& path, const MirrorFile& m) {
  const Eigen::Vector3d n = mirrorNormal(m.params);
  cv::FileStorage fs = io::openFileStorageForWriting(path);
  fs << "mirror_normal" << toCv(n) << "mirror_distance" << m.params.r << "G"
     << toCv(mirrorTransform(m.params));
  fs << "mirror_theta" << m.params.theta << "mirror_phi" << m.params.phi;
  fs << "rms_direct" << m.rmsDirect << "rms_mirror" << m.rmsMirror;
  fs << "iterations" << m.iterations << "converged" << static_cast<int>(m.converged);
  io::commitFileStorage(path, fs);
}

MirrorFile readMirror(const std::string& path) {
  const Reader in(path);
  MirrorFile m;
  const Eigen::Vector3d n = in.fixed<3, 1>("mirror_normal");
  const double d = in.real("mirror_distance");
  const Eigen::Matrix4d G = in.fixed<4, 4>("G");
  if (std::abs(n.norm() - 1) > 1e-6)
    in.fail("mirror_normal", "not a unit vector (|n| = " + std::to_string(n.norm()) + ")");
  if (!(d > 0)) in.fail("mirror_distance", "must be > 0");
  if ((G - mirrorTransform(n, d)).norm() > 1e-6 * (1 + d)) {
    in.fail("G", "does not match mirror_normal and mirror_distance (Eq. 4.1)");
  }
  m.params = mirrorParamsFromPlane(n, d);
  if (in.has("rms_direct")) m.rmsDirect = in.real("rms_direct");
  if (in.has("rms_mirror")) m.rmsMirror = in.real("rms_mirror");
  if (in.has("iterations")) m.iterations = in.integer("iterations");
  if (in.has("converged")) m.converged = in.integer("converged") != 0;
  return m;
}

}  // namespace strand::geometry
