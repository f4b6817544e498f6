"""Shared helpers of the Python module's tests: small synthetic images, the
cross-backend tolerances (read from the one C++ list), the devices here."""

import os
import re

import numpy as np
import pytest

import strand

SOURCE_DIR = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
TOLERANCES_HPP = os.path.join(SOURCE_DIR, "host", "eval", "include", "strand", "eval", "tolerances.hpp")


def tolerance(name):
    """A constant of strand/eval/tolerances.hpp, e.g. tolerance('kFrangiVesselness')."""
    with open(TOLERANCES_HPP) as f:
        text = f.read()
    m = re.search(r"inline constexpr double " + name + r" = ([0-9.eE+-]+);", text)
    assert m, f"{name} not found in {TOLERANCES_HPP}"
    return float(m.group(1))


def line_scene(width=128, height=96, seed=0):
    """Bright curved and straight lines (about 1.5 px half-width) on a dark,
    slightly noisy background, float32 in [0, 1]."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    d1 = np.abs(y - (0.3 * height + 8 * np.sin(x / 13.0)))
    d2 = np.abs((x - 0.6 * width) * 0.8 + (y - 0.5 * height) * 0.6)
    d3 = np.abs(np.hypot(x - 0.25 * width, y - 0.75 * height) - 14.0)
    d = np.minimum(np.minimum(d1, d2), d3)
    img = 0.15 + 0.6 * np.exp(-d * d / (2 * 1.5 ** 2))
    img += np.random.default_rng(seed).normal(0, 0.01, img.shape)
    return np.clip(img, 0, 1).astype(np.float32)


def gpu_devices():
    """strand.Device for every GPU backend that has a device here."""
    found = []
    for backend in ("vulkan", "opencl"):
        try:
            found.append(strand.Device(backend))
        except strand.BackendUnavailable:
            pass
    return found


@pytest.fixture(scope="session")
def cpu():
    return strand.Device("cpu")


@pytest.fixture(scope="session")
def gpus():
    return gpu_devices()
