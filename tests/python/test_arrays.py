"""NumPy in and out without copies where the layout allows."""

import numpy as np
import pytest

import strand
from strand import _strand

from conftest import line_scene


def address(a):
    return a.__array_interface__["data"][0]


def test_output_array_owns_the_engine_image_without_a_copy():
    a = _strand._test_image(5, 3, 2)
    assert a.shape == (3, 5, 2) and a.dtype == np.float32
    assert type(a.base).__name__ == "PyCapsule"
    # The array is a view of the Image's own buffer.
    assert address(a) == _strand._owned_image_data(a.base)
    assert np.all(a == 0.5)
    grey = _strand._test_image(4, 2, 1)
    assert grey.shape == (2, 4)


def test_frangi_outputs_are_views_of_their_images():
    r = strand.frangi(line_scene())
    for port in ("vesselness", "direction", "scale"):
        a = r[port]
        assert address(a) == _strand._owned_image_data(a.base), port
    assert r["vesselness"].shape == (96, 128)
    assert r["direction"].shape == (96, 128, 2)


def test_output_outlives_everything_else():
    a = strand.frangi(line_scene())["vesselness"]
    b = a.copy()
    del a  # drops the capsule, which frees the Image
    c = strand.frangi(line_scene())["vesselness"]
    assert np.array_equal(b, c)


@pytest.mark.parametrize("dtype, type_name", [(np.uint8, "u8"), (np.uint16, "u16"), (np.float32, "f32")])
def test_contiguous_input_is_viewed_in_place(dtype, type_name):
    a = np.zeros((96, 128), dtype)
    v = _strand._view_of(a)
    assert v["data"] == address(a) and not v["copied"]
    assert v["type"] == type_name and v["layout"] == "grey"
    assert v["stride"] == 128 * a.itemsize


def test_row_strided_input_is_viewed_in_place():
    big = np.zeros((120, 200), np.float32)
    crop = big[10:106, 20:148]  # rows 200 floats apart, pixels contiguous
    v = _strand._view_of(crop)
    assert not v["copied"] and v["data"] == address(crop)
    assert v["stride"] == 200 * 4 and (v["width"], v["height"]) == (128, 96)


def test_colour_layouts():
    rgb = np.zeros((96, 128, 3), np.uint8)
    assert _strand._view_of(rgb)["layout"] == "rgb"
    assert _strand._view_of(rgb, "bgr")["layout"] == "bgr"
    assert _strand._view_of(np.zeros((96, 128, 4), np.uint16))["layout"] == "rgba"
    assert _strand._view_of(np.zeros((96, 128, 1), np.float32))["layout"] == "grey"


def test_non_contiguous_input_is_copied_and_gives_the_same_result():
    scene = line_scene()
    wide = np.repeat(scene, 2, axis=1)  # 96 x 256
    strided = wide[:, ::2]  # every other pixel: not viewable
    assert _strand._view_of(strided)["copied"]
    fortran = np.asfortranarray(scene)
    assert _strand._view_of(fortran)["copied"]
    assert _strand._view_of(scene[::-1])["copied"]  # negative row stride
    flipped = scene[::-1][::-1]  # negative strides twice: back to positive, a view
    assert not _strand._view_of(flipped)["copied"]
    ref = strand.frangi(scene)["vesselness"]
    assert np.array_equal(strand.frangi(strided)["vesselness"], ref)
    assert np.array_equal(strand.frangi(fortran)["vesselness"], ref)
    assert np.array_equal(strand.frangi(scene[::-1].copy()[::-1])["vesselness"], ref)


def test_uint8_and_uint16_are_scaled_to_unit_range():
    scene = line_scene()
    u8 = np.round(scene * 255).astype(np.uint8)
    u16 = u8.astype(np.uint16) * 257  # the same values in 16 bits
    f = (u8.astype(np.float32) / np.float32(255))
    ref = strand.frangi(f)["vesselness"]
    np.testing.assert_allclose(strand.frangi(u8)["vesselness"], ref, rtol=1e-5, atol=1e-12)
    np.testing.assert_allclose(strand.frangi(u16)["vesselness"], ref, rtol=1e-5, atol=1e-12)


def test_colour_is_converted_to_luma():
    scene = line_scene()
    rgb = np.stack([scene, scene * 0.5, scene * 0.25], axis=2).astype(np.float32)
    luma = (np.float32(0.299) * rgb[..., 0] + np.float32(0.587) * rgb[..., 1]
            + np.float32(0.114) * rgb[..., 2]).astype(np.float32)
    ref = strand.frangi(luma)["vesselness"]
    np.testing.assert_allclose(strand.frangi(rgb)["vesselness"], ref, rtol=1e-4, atol=1e-12)
    bgr = np.ascontiguousarray(rgb[..., ::-1])
    np.testing.assert_allclose(strand.frangi(bgr, layout="bgr")["vesselness"], ref, rtol=1e-4, atol=1e-12)
    # Read as rgb, the swapped channels give another luma.
    assert not np.allclose(strand.frangi(bgr)["vesselness"], ref, rtol=1e-3)
