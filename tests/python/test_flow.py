"""Optical flow from Python: keyword parameters with the engine's defaults,
a known shift recovered, cpu vs GPU within tolerances.hpp."""

import numpy as np
import pytest

import strand

from conftest import tolerance


def textured(width=128, height=96, dx=0.0, dy=0.0):
    """A smooth random texture sampled at (x - dx, y - dy): frame 2 of a
    pair moved by (dx, dy) pixels."""
    rng = np.random.default_rng(3)
    k = rng.normal(size=(6, 3))  # 6 plane waves: frequency x, y, phase
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    x, y = x - dx, y - dy
    img = sum(np.sin(0.08 * (1 + abs(a)) * x + 0.08 * (1 + abs(b)) * y + 3 * c) for a, b, c in k)
    return (0.5 + img / 12).astype(np.float32)


def test_defaults_are_the_engines():
    p = strand.FlowParams()
    assert (p.alpha, p.gamma, p.eta, p.outer_iterations, p.sor_iterations, p.border) == (
        pytest.approx(0.08), pytest.approx(20.0), pytest.approx(0.75), 5, 10, "clamp")
    assert strand.FlowParams(alpha=0.2, border="mirror").border == "mirror"


def test_recovers_a_known_shift():
    f1, f2 = textured(), textured(dx=1.5, dy=-0.75)
    flow = strand.optical_flow(f1, f2)
    assert flow.shape == (96, 128, 2) and flow.dtype == np.float32
    inner = flow[12:-12, 12:-12]
    assert abs(np.median(inner[..., 0]) - 1.5) < 0.05
    assert abs(np.median(inner[..., 1]) + 0.75) < 0.05
    # Keyword parameters reach the engine: a single SOR sweep and one warp
    # give a different flow.
    rough = strand.optical_flow(f1, f2, outer_iterations=1, sor_iterations=1)
    assert np.abs(rough - flow).max() > 1e-3


def test_gpu_backends_agree_with_cpu(cpu, gpus):
    if not gpus:
        pytest.skip("no Vulkan or OpenCL device here")
    f1, f2 = textured(), textured(dx=1.5, dy=-0.75)
    ref = strand.optical_flow(f1, f2, device=cpu)
    for dev in gpus:
        flow = strand.optical_flow(f1, f2, device=dev)
        epe = np.hypot(*(flow - ref).transpose(2, 0, 1)).mean()
        assert epe <= tolerance("kFlowMeanEndpointPx"), (dev, epe)
