"""Engine errors arrive as strand.Error subclasses with the engine's message."""

import os

import numpy as np
import pytest

import strand
from strand import _strand

from conftest import line_scene

CLASSES = [
    (strand.ErrorCode.InvalidArgument, strand.InvalidArgument, ValueError),
    (strand.ErrorCode.InvalidImage, strand.InvalidImage, ValueError),
    (strand.ErrorCode.BackendUnavailable, strand.BackendUnavailable, None),
    (strand.ErrorCode.DeviceFailure, strand.DeviceFailure, None),
    (strand.ErrorCode.CompileFailure, strand.CompileFailure, None),
    (strand.ErrorCode.Io, strand.IoError, OSError),
    (strand.ErrorCode.Internal, strand.InternalError, None),
]


@pytest.mark.parametrize("code, cls, builtin", CLASSES)
def test_every_code_has_its_class(code, cls, builtin):
    with pytest.raises(cls) as e:
        _strand._raise(code, "the context", "the message")
    assert isinstance(e.value, strand.Error) and isinstance(e.value, RuntimeError)
    if builtin is not None:
        assert isinstance(e.value, builtin)
    assert e.value.code == code
    assert e.value.context == "the context"
    assert str(e.value) == "the context: the message"
    others = [c for _, c, _ in CLASSES if c is not cls]
    assert not any(isinstance(e.value, c) for c in others)


def test_invalid_argument_from_a_parameter():
    with pytest.raises(strand.InvalidArgument, match="sigma") as e:
        strand.frangi(line_scene(), sigmas=[-1.0])
    assert e.value.code == strand.ErrorCode.InvalidArgument
    with pytest.raises(ValueError, match="polarity"):
        strand.FrangiParams(polarity="sideways")
    with pytest.raises(strand.InvalidArgument, match="'auto'"):
        strand.FrangiParams(c="big")
    with pytest.raises(strand.InvalidArgument, match="mode"):
        strand.BlurParams(mode="box")
    with pytest.raises(strand.InvalidArgument, match="alpha"):
        strand.FlowParams(alpha=-1.0)
    with pytest.raises(TypeError):
        strand.frangi(line_scene(), sigma=2.0)  # not a FrangiParams keyword


def test_invalid_image():
    with pytest.raises(strand.InvalidImage, match="dtype float64"):
        strand.frangi(np.zeros((96, 128)))
    with pytest.raises(strand.InvalidImage, match=r"shape \(96, 128, 2\)"):
        strand.frangi(np.zeros((96, 128, 2), np.float32))
    with pytest.raises(strand.InvalidImage, match="shape"):
        strand.frangi(np.zeros(128, np.float32))
    with pytest.raises(strand.InvalidImage, match="empty"):
        strand.frangi(np.zeros((0, 128), np.float32))
    nan = line_scene()
    nan[5, 7] = np.nan
    with pytest.raises(strand.InvalidImage):
        strand.frangi(nan)
    with pytest.raises(strand.InvalidImage, match="layout 'bgr'"):
        strand.frangi(np.zeros((96, 128, 4), np.uint8), layout="bgr")
    with pytest.raises(strand.InvalidImage, match="same size|size"):
        strand.optical_flow(line_scene(), line_scene(64, 48))


def test_backend_unavailable():
    with pytest.raises(strand.BackendUnavailable) as e:
        strand.Device("cpu", 7)
    assert "#7" in str(e.value) or "7" in str(e.value)
    with pytest.raises(strand.InvalidArgument, match="metal"):
        strand.Device("metal")


def test_io_error(tmp_path):
    missing = os.path.join(tmp_path, "no-such-rig.yml")
    with pytest.raises(strand.IoError, match="no-such-rig.yml") as e:
        strand.read_rig(missing)
    assert isinstance(e.value, OSError)
    bad = tmp_path / "bad.yml"
    bad.write_text("%YAML:1.0\n---\nimage_width: 128\n")
    with pytest.raises(strand.IoError, match="K1|image_height"):
        strand.read_rig(str(bad))
