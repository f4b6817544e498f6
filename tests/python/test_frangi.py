"""Frangi and the directional blur from Python: against scikit-image on the
same array, multi-scale and polarity identities, and cpu vs GPU backends
within the tolerances of strand/eval/tolerances.hpp."""

import math
import os

import numpy as np
import pytest

import strand

from conftest import line_scene, tolerance

skimage = pytest.importorskip("skimage")
from skimage.filters import frangi as sk_frangi  # noqa: E402
from skimage import io as skio  # noqa: E402


def camera_crop():
    """128x96 uint8 crop of scikit-image's bundled camera.png (the tripod and
    coat), read from disk."""
    path = os.path.join(os.path.dirname(skimage.__file__), "data", "camera.png")
    if not os.path.exists(path):
        pytest.skip(f"{path} is not installed")
    return np.ascontiguousarray(skio.imread(path)[300:396, 200:328])


def corr(a, b):
    return float(np.corrcoef(a.ravel(), b.ravel())[0, 1])


@pytest.mark.parametrize("sigma", [2.0, 3.0])
@pytest.mark.parametrize("polarity", ["bright", "dark"])
def test_matches_skimage_on_the_same_array(sigma, polarity):
    img = camera_crop()  # handed to strand as uint8: /255 inside
    grey = img.astype(np.float32) / np.float32(255)
    v = strand.frangi(img, sigmas=[sigma], beta=0.5, c=15.0, polarity=polarity)["vesselness"]
    vk = sk_frangi(grey.astype(np.float64), sigmas=[sigma], beta=0.5, gamma=15.0,
                   black_ridges=(polarity == "dark"), mode="reflect")
    r = math.ceil(4 * sigma)
    inner = (slice(r, -r), slice(r, -r))
    c = corr(v[inner], vk[inner])
    ratio = float(v[inner].max() / vk[inner].max())
    # scripts/compare-skimage's bound (docs/skimage-comparison.md: 0.987 to
    # 0.9998 for sigma 2 to 4 on whole photographs). The peak ratio measured
    # there is 1.06 to 1.56: skimage's np.gradient Hessian smooths more and
    # lowers its peak. A swapped polarity, a missing sigma^2 normalisation or
    # another c moves these by far more.
    assert c >= 0.99, f"corr {c:.4f}"
    assert 1.0 <= ratio <= 1.6, f"max ratio {ratio:.3f}"


def test_multi_scale_is_the_per_pixel_maximum():
    scene = line_scene()
    sigmas = [1.5, 2.0, 3.0]
    singles = np.stack([strand.frangi(scene, sigmas=[s])["vesselness"] for s in sigmas])
    multi = strand.frangi(scene, sigmas=sigmas)
    np.testing.assert_allclose(multi["vesselness"], singles.max(axis=0), rtol=1e-6, atol=0)
    strong = multi["vesselness"] > 0.01 * multi["vesselness"].max()
    best = singles.argmax(axis=0)
    agree = np.mean(multi["scale"][strong] == best[strong])
    assert agree > 0.999
    assert set(np.unique(multi["scale"][strong])) > {0.0}  # more than one scale wins somewhere


def test_dark_ridges_are_bright_ridges_of_the_inverted_image():
    scene = line_scene()
    bright = strand.frangi(scene, c="auto")["vesselness"]
    dark = strand.frangi((1 - scene).astype(np.float32), c="auto", polarity="dark")["vesselness"]
    np.testing.assert_allclose(dark, bright, rtol=1e-4, atol=1e-6 * bright.max())
    # And the other polarity finds almost nothing on the lines.
    wrong = strand.frangi(scene, c="auto", polarity="dark")["vesselness"]
    lines = bright > 0.3 * bright.max()
    assert wrong[lines].mean() < 0.1 * bright[lines].mean()


def test_c_scales_the_response():
    scene = line_scene()
    v15 = strand.frangi(scene, c=15.0)["vesselness"]
    v01 = strand.frangi(scene, c=0.1)["vesselness"]
    auto = strand.frangi(scene, c="auto")["vesselness"]
    assert v15.max() < 1e-3 < 0.1 < v01.max() <= 1.0
    assert 0.1 < auto.max() <= 1.0
    assert strand.FrangiParams(c="auto").c == "auto"


def test_direction_follows_the_line():
    # One straight bright line at 30 degrees: v1 (the direction) runs along it.
    y, x = np.mgrid[0:96, 0:128].astype(np.float64)
    angle = math.radians(30)
    d = (x - 64) * math.sin(angle) - (y - 48) * math.cos(angle)
    img = (0.1 + 0.8 * np.exp(-d * d / (2 * 1.5 ** 2))).astype(np.float32)
    r = strand.frangi(img, sigmas=[2.0], c="auto")
    v, dirn = r["vesselness"], r["direction"]
    on = v > 0.5 * v.max()
    phi = np.degrees(np.arctan2(dirn[..., 1][on], dirn[..., 0][on])) % 180
    err = np.minimum(np.abs(phi - 30), 180 - np.abs(phi - 30))
    assert np.median(err) < 1.0
    # |V'| is V.
    np.testing.assert_allclose(np.hypot(dirn[..., 0], dirn[..., 1]), v, rtol=1e-5, atol=1e-7)


def test_blur_in_frangi_equals_the_separate_call():
    scene = line_scene()
    r = strand.frangi(scene, sigmas=[2.0], c="auto", blur=strand.BlurParams(sigma=1.5))
    separate = strand.directional_blur(r["direction"], sigma=1.5)
    assert separate.shape == (96, 128, 2)
    np.testing.assert_allclose(r["blurred_direction"], separate, rtol=1e-6, atol=1e-7)
    assert not np.allclose(separate, r["direction"], atol=1e-3)  # it does blur
    assert "frangi" in r["timings"] and "directional_blur" in r["timings"]


def relative_max(a, ref):
    return float(np.abs(a - ref).max() / np.abs(ref).max())


def test_gpu_backends_agree_with_cpu(cpu, gpus):
    if not gpus:
        pytest.skip("no Vulkan or OpenCL device here")
    scene = line_scene()
    kw = dict(sigmas=[1.5, 2.0, 3.0], c="auto", blur=strand.BlurParams(sigma=1.5))
    ref = strand.frangi(scene, device=cpu, **kw)
    vc = ref["vesselness"]
    strong = vc > tolerance("kFrangiStrongFraction") * vc.max()
    for dev in gpus:
        r = strand.frangi(scene, device=dev, **kw)
        assert relative_max(r["vesselness"], vc) <= tolerance("kFrangiVesselness"), dev
        a = np.arctan2(r["direction"][..., 1], r["direction"][..., 0])[strong]
        b = np.arctan2(ref["direction"][..., 1], ref["direction"][..., 0])[strong]
        diff = np.degrees(np.abs(np.angle(np.exp(2j * (a - b))))) / 2  # sign-free angle
        assert diff.max() <= tolerance("kFrangiDirectionDeg"), dev
        mismatch = np.mean(r["scale"][strong] != ref["scale"][strong])
        assert mismatch <= tolerance("kFrangiScaleMismatch"), dev
        b_gpu, b_cpu = r["blurred_direction"], ref["blurred_direction"]
        d = np.minimum(np.hypot(*(b_gpu - b_cpu).transpose(2, 0, 1)),
                       np.hypot(*(b_gpu + b_cpu).transpose(2, 0, 1))) / np.hypot(*b_cpu.transpose(2, 0, 1)).max()
        kept = np.sort(d.ravel())[: int(d.size * (1 - tolerance("kBlurSignOutlierFraction")))]
        assert kept.max() <= tolerance("kBlurSign"), dev
