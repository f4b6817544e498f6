"""strand.Pipeline: frames in flight, results equal the one-call functions,
several inputs, latency statistics, devices listed and chosen."""

import sys
import threading
import time

import numpy as np
import pytest

import strand

from conftest import line_scene, tolerance


def test_devices_and_choice():
    devs = strand.devices()
    cpus = [d for d in devs if d.backend == "cpu"]
    assert len(cpus) == 1 and cpus[0].index == 0 and cpus[0].name
    assert all(d.backend == "cpu" for d in strand.devices("cpu"))
    dev = strand.Device("cpu", 0)
    assert dev.backend == "cpu" and dev.info.type == "cpu" and dev.info.compute_units >= 1
    assert "cpu" in repr(dev)
    auto = strand.Device("auto")
    assert auto.backend in ("cpu", "vulkan", "opencl")
    for d in devs:  # every listed device can be opened by backend and index
        assert strand.Device(d.backend, d.index).name == d.name


def test_two_frames_in_flight_match_the_one_call_function(cpu):
    frames = [line_scene(seed=s) for s in range(6)]
    p = strand.Pipeline(cpu, 128, 96, stages=[strand.FrangiParams(sigmas=[2.0], c="auto"),
                                             strand.BlurParams(sigma=1.5)],
                        readback=["vesselness", "blurred_direction"], frames_in_flight=2, warmup_frames=1)
    assert p.inputs == ["image"] and p.readback == ["vesselness", "blurred_direction"]
    ids = [p.submit(frames[0]), p.submit(frames[1])]  # two submitted before any wait
    results = []
    for f in frames[2:]:
        results.append(p.wait(ids.pop(0)))
        ids.append(p.submit(f))
    results += [p.wait(i) for i in ids]
    assert [r["frame"] for r in results] == list(range(6))
    for f, r in zip(frames, results):
        one = strand.frangi(f, device=cpu, sigmas=[2.0], c="auto", blur=strand.BlurParams(sigma=1.5))
        assert np.array_equal(r["outputs"]["vesselness"], one["vesselness"])
        assert np.array_equal(r["outputs"]["blurred_direction"], one["blurred_direction"])
        # The array goes in as an image view: converted on the device first.
        assert set(r["timings"]) == {"convert", "frangi", "directional_blur"} and r["latency_ms"] > 0
    # Frames differ, so do results (the slots are not mixed up).
    assert not np.array_equal(results[0]["outputs"]["vesselness"], results[1]["outputs"]["vesselness"])
    stats = {s["path"]: s for s in p.latency()}
    assert any(s["frames"] == 5 for s in stats.values())  # 6 frames, 1 warm-up
    with pytest.raises(strand.InvalidArgument):
        p.wait(5)  # each id is returned once


def test_gpu_pipelines_keep_frames_apart_and_agree_with_cpu(cpu, gpus):
    if not gpus:
        pytest.skip("no Vulkan or OpenCL device here")
    frames = [line_scene(seed=s) for s in range(4)]
    params = strand.FrangiParams(sigmas=[2.0], c="auto")
    refs = [strand.frangi(f, device=cpu, sigmas=[2.0], c="auto")["vesselness"] for f in frames]
    for dev in gpus:
        p = strand.Pipeline(dev, 128, 96, stages=[params], readback=["vesselness"], frames_in_flight=2)
        ids = [p.submit(frames[0]), p.submit(frames[1])]
        got = [p.wait(ids[0])]
        ids.append(p.submit(frames[2]))
        got.append(p.wait(ids[1]))
        ids.append(p.submit(frames[3]))
        got += [p.wait(ids[2]), p.wait(ids[3])]
        for r, ref in zip(got, refs):
            v = r["outputs"]["vesselness"]
            assert np.abs(v - ref).max() / ref.max() <= tolerance("kFrangiVesselness"), dev


def test_flow_pipeline_takes_a_dict_of_frames(cpu):
    p = strand.Pipeline(cpu, 128, 96, stages=["optical_flow"])
    assert p.inputs == ["previous", "image"] and p.readback == ["flow"]
    a, b = line_scene(seed=1), line_scene(seed=2)
    r = p.wait(p.submit({"previous": a, "image": b}))
    np.testing.assert_array_equal(r["outputs"]["flow"], strand.optical_flow(a, b, device=cpu))
    with pytest.raises(strand.InvalidArgument, match="dict"):
        p.submit(a)
    with pytest.raises(strand.InvalidArgument, match="'next' is not an input"):
        p.submit({"previous": a, "next": b})


def test_pipeline_errors(cpu):
    with pytest.raises(strand.InvalidArgument, match="no stage writes 'flow'"):
        strand.Pipeline(cpu, 128, 96, stages=["frangi"], readback=["flow"])
    with pytest.raises(strand.InvalidArgument, match="stages\\[1\\]"):
        strand.Pipeline(cpu, 128, 96, stages=["frangi", 42])
    with pytest.raises(strand.InvalidArgument, match="warp"):
        strand.Pipeline(cpu, 128, 96, stages=["warp"])
    p = strand.Pipeline(cpu, 128, 96, stages=["frangi"])
    with pytest.raises(strand.InvalidImage, match="64x48"):
        p.submit(line_scene(64, 48))


def test_other_threads_run_while_a_frame_is_computed(cpu):
    # With preemption switched off, the helper thread can run only when the
    # main thread gives up the GIL: it counts inside wait() only because the
    # module releases the GIL there. Counted, not timed.
    p = strand.Pipeline(cpu, 128, 96, stages=[strand.FrangiParams(sigmas=[1.0, 2.0, 3.0, 4.0])])
    scene = line_scene()
    stop = threading.Event()
    ticks = []

    def count():
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.0002)  # gives the GIL back

    old = sys.getswitchinterval()
    sys.setswitchinterval(100.0)
    t = threading.Thread(target=count)
    t.start()
    advanced = 0
    try:
        for _ in range(10):
            before = len(ticks)
            p.wait(p.submit(scene))
            advanced += len(ticks) > before
    finally:
        stop.set()
        t.join()
        sys.setswitchinterval(old)
    assert advanced > 0


def test_version():
    assert strand.__version__.count(".") == 2
