// The Frangi stage's host-side description: validation and kernel taps.
#include <gtest/gtest.h>

#include <cmath>

#include "strand/error.hpp"
#include "strand/frangi.hpp"

using namespace strand;

namespace {

ErrorCode codeOf(const FrangiParams& p, int w = 0, int h = 0) {
  try {
    p.validate(w, h);
  } catch (const Error& e) {
    return e.code();
  }
  return ErrorCode::Internal;  // "no error" marker for these tests
}

}  // namespace

TEST(FrangiParams, DefaultsAreValid) {
  FrangiParams p;
  EXPECT_NO_THROW(p.validate(128, 96));
  EXPECT_FLOAT_EQ(p.beta, 0.5f);
  EXPECT_FLOAT_EQ(p.c, 15.0f);
}

TEST(FrangiParams, RejectsBadValues) {
  FrangiParams p;
  p.sigmas = {};
  EXPECT_EQ(codeOf(p), ErrorCode::InvalidArgument);
  p.sigmas = {0.0f};
  EXPECT_EQ(codeOf(p), ErrorCode::InvalidArgument);
  p.sigmas = {-1.0f};
  EXPECT_EQ(codeOf(p), ErrorCode::InvalidArgument);
  p.sigmas = {NAN};
  EXPECT_EQ(codeOf(p), ErrorCode::InvalidArgument);
  p.sigmas = {2.0f};
  p.beta = 0.0f;
  EXPECT_EQ(codeOf(p), ErrorCode::InvalidArgument);
  p.beta = 0.5f;
  p.c = -1.0f;
  EXPECT_EQ(codeOf(p), ErrorCode::InvalidArgument);
  p.cAuto = true;  // c is ignored then
  EXPECT_EQ(codeOf(p), ErrorCode::Internal);
}

TEST(FrangiParams, KernelLargerThanImageIsAnError) {
  FrangiParams p;
  p.sigmas = {3.0f};  // radius 12: needs 25 pixels
  EXPECT_EQ(codeOf(p, 24, 100), ErrorCode::InvalidArgument);
  EXPECT_EQ(codeOf(p, 25, 25), ErrorCode::Internal);
  try {
    p.validate(20, 20);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("larger than"), std::string::npos) << e.what();
  }
}

TEST(GaussianKernels, RadiusIsAtLeastFourSigma) {
  for (float s : {0.3f, 1.0f, 1.5f, 2.0f, 2.25f, 5.0f}) {
    EXPECT_GE(FrangiParams::radiusFor(s), std::ceil(4.0f * s) - 1e-3f) << s;
    EXPECT_EQ(makeGaussianDerivativeKernels(s).radius, FrangiParams::radiusFor(s));
  }
}

TEST(GaussianKernels, MomentsAreExact) {
  for (float s : {0.8f, 1.5f, 3.0f}) {
    const auto k = makeGaussianDerivativeKernels(s);
    double s0 = 0, m1 = 0, s2 = 0, m2 = 0, odd0 = 0;
    for (int j = -k.radius; j <= k.radius; ++j) {
      s0 += k.g0()[j + k.radius];
      odd0 += j * k.g0()[j + k.radius];
      m1 += j * k.g1()[j + k.radius];
      s2 += k.g2()[j + k.radius];
      m2 += j * j * k.g2()[j + k.radius];
    }
    EXPECT_NEAR(s0, 1.0, 1e-6);
    EXPECT_NEAR(odd0, 0.0, 1e-6);
    EXPECT_NEAR(m1, -1.0, 1e-6);
    EXPECT_NEAR(s2, 0.0, 1e-6);
    EXPECT_NEAR(m2, 2.0, 1e-5);
    // Shapes: g0 peaks at the centre, g1 is odd, g2 is negative at the centre.
    EXPECT_GT(k.g0()[k.radius], k.g0()[k.radius + 1]);
    EXPECT_NEAR(k.g1()[k.radius - 1], -k.g1()[k.radius + 1], 1e-7);
    EXPECT_LT(k.g2()[k.radius], 0.0f);
  }
}
