#!/usr/bin/python3
"""What the Python module adds over the C++ pipeline, on the same frames.

Writes --distinct synthetic 640x480 float32 frames to a raw file, then runs
them, cycled, through a Frangi (+ optional blur) pipeline with frames in
flight, --repeats pairs of runs (alternating which of the two goes first):

  * C++:    build/strand_pipeline_overhead_bench (Pipeline::submit(ImageView)
            on the raw buffer, wait() once `depth` frames are pending);
  * Python: strand.Pipeline.submit(array) / wait(id) in the same loop, each
            frame a view of one big array (no copy on the way in).

Both run the cpu backend unless --backend says otherwise, with the same
frame count, warm-up and depth, each in a fresh process with the same
environment. glibc's malloc adapts its mmap and trim thresholds to what a
process has freed before, and the engine allocates each frame's images
anew: in a fresh C++ process every frame's megabytes are mmapped and
page-faulted again, while numpy's import has already raised the thresholds
in a Python process, which made Python look 40 % *faster* than C++. So by
default both children run with the thresholds fixed (--malloc fixed:
GLIBC_TUNABLES mmap_threshold 32 MiB, trim_threshold 256 MiB); --malloc
default measures the processes as they come. Reported (median over the repeats): frames/s,
overhead % = (1 - fps_python / fps_c++) * 100 (of the medians, and the
median of each back-to-back pair's), the added time per frame, and the
added latency (median submit-to-wait-return, Python minus C++). One JSON object on stdout.

  /usr/bin/python3 bench/python_overhead.py --build build
"""

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time


def frames_of(n, width, height):
    import numpy as np
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    out = np.empty((n, height, width), np.float32)
    for i in range(n):
        d = np.abs(y - (0.3 * height + 20 * np.sin(x / 40.0 + i)))
        out[i] = 0.15 + 0.6 * np.exp(-d * d / 4.5)
    return out


def run_python(strand, frames, args):
    import numpy as np
    dev = strand.Device(args.backend)
    stages = [strand.FrangiParams(sigmas=args.sigmas)]
    readback = ["vesselness"]
    if args.blur > 0:
        stages.append(strand.BlurParams(sigma=args.blur))
        readback.append("blurred_direction")
    h, w = frames.shape[1:]
    p = strand.Pipeline(dev, w, h, stages=stages, readback=readback,
                        frames_in_flight=args.frames_in_flight, warmup_frames=args.warmup)
    pending = []
    latency = []
    start = end = 0.0
    collected = 0
    outputs = 0

    def finish_oldest():
        nonlocal start, end, collected, outputs
        fid, t0 = pending.pop(0)
        r = p.wait(fid)
        now = time.perf_counter()
        outputs += len(r["outputs"])
        if collected >= args.warmup:
            latency.append((now - t0) * 1000)
        if collected == args.warmup - 1:
            start = now
        end = now
        collected += 1

    for i in range(args.warmup + args.frames):
        t0 = time.perf_counter()
        if len(pending) == args.frames_in_flight:
            finish_oldest()
        pending.append((p.submit(frames[i % len(frames)]), t0))
    while pending:
        finish_oldest()
    seconds = end - start
    return {"api": "python", "backend": args.backend, "device": dev.name, "seconds": seconds,
            "fps": args.frames / seconds, "latency_median_ms": statistics.median(latency),
            "latency_p90_ms": sorted(latency)[min(len(latency) - 1, int(0.9 * len(latency)))],
            "outputs_read": outputs,
            "pipeline_latency": [{"path": s["path"], "frames": s["frames"], "median_ms": s["median_ms"]}
                                 for s in p.latency()]}


MALLOC_FIXED = "glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=268435456"


def child_env(args):
    env = dict(os.environ)
    if args.malloc == "fixed":
        env["GLIBC_TUNABLES"] = MALLOC_FIXED
    return env


def run_python_child(path, args):
    """This script's Python loop in a fresh interpreter (--child)."""
    cmd = [sys.executable, os.path.abspath(__file__), "--child", path] + [
        a for a in sys.argv[1:]]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, text=True, check=True, env=child_env(args))
    return json.loads(p.stdout)


def run_cpp(binary, path, frames, args):
    h, w = frames.shape[1:]
    cmd = [binary, "--frames", path, "--width", str(w), "--height", str(h), "--count", str(args.frames),
           "--warmup", str(args.warmup), "--frames-in-flight", str(args.frames_in_flight),
           "--backend", args.backend, "--sigmas", ",".join(repr(s) for s in args.sigmas),
           "--blur", repr(args.blur)]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, text=True, check=True, env=child_env(args))
    return json.loads(p.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default="build", help="the build folder (python/ and the C++ bench)")
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--frames", type=int, default=60, help="timed frames per run")
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--frames-in-flight", type=int, default=2)
    ap.add_argument("--distinct", type=int, default=8, help="distinct frames, cycled")
    ap.add_argument("--sigmas", type=lambda s: [float(v) for v in s.split(",")], default=[2.0])
    ap.add_argument("--blur", type=float, default=0.0, help="directional blur sigma (0: Frangi only)")
    ap.add_argument("--malloc", choices=["fixed", "default"], default="fixed",
                    help="glibc malloc thresholds of both children (see above)")
    ap.add_argument("--child", help=argparse.SUPPRESS)  # internal: run the Python loop on this frame file
    ap.add_argument("--repeats", type=int, default=6, help="C++ / Python run pairs, alternating which goes first")
    args = ap.parse_args()

    build = os.path.abspath(args.build)
    sys.path.insert(0, os.path.join(build, "python"))
    import strand
    if args.child:
        import numpy as np
        frames = np.fromfile(args.child, np.float32).reshape(-1, args.height, args.width)
        print(json.dumps(run_python(strand, frames, args)))
        return
    binary = os.path.join(build, "strand_pipeline_overhead_bench")
    frames = frames_of(args.distinct, args.width, args.height)
    path = os.path.join(build, "python-overhead-frames.f32")
    frames.tofile(path)
    cpp, py = [], []
    try:
        for k in range(args.repeats):  # alternating which goes first: the load drifts
            if k % 2:
                py.append(run_python_child(path, args))
            cpp.append(run_cpp(binary, path, frames, args))
            if not k % 2:
                py.append(run_python_child(path, args))
    finally:
        os.remove(path)

    def med(runs, key):
        return statistics.median(r[key] for r in runs)

    fps_c, fps_p = med(cpp, "fps"), med(py, "fps")
    lat_c, lat_p = med(cpp, "latency_median_ms"), med(py, "latency_median_ms")
    print(json.dumps({
        "benchmark": "python_overhead", "strand_version": strand.__version__,
        "python": sys.version.split()[0], "machine": platform.machine(), "cpus": os.cpu_count(),
        "backend": args.backend, "device": py[0]["device"], "width": args.width, "height": args.height,
        "sigmas": args.sigmas, "blur_sigma": args.blur, "frames": args.frames, "warmup": args.warmup,
        "frames_in_flight": args.frames_in_flight, "repeats": args.repeats, "malloc": args.malloc,
        "glibc_tunables": MALLOC_FIXED if args.malloc == "fixed" else os.environ.get("GLIBC_TUNABLES", ""),
        "cpp_fps": fps_c, "python_fps": fps_p, "overhead_pct": (1 - fps_p / fps_c) * 100,
        # Each pair ran back to back, so its ratio sees the same machine load.
        "pair_overhead_pct_median": statistics.median((1 - p["fps"] / c["fps"]) * 100 for c, p in zip(cpp, py)),
        "added_frame_ms": 1000 / fps_p - 1000 / fps_c,
        "cpp_latency_median_ms": lat_c, "python_latency_median_ms": lat_p,
        "added_latency_ms": lat_p - lat_c,
        "runs": {"cpp": cpp, "python": py},
    }, indent=1))


if __name__ == "__main__":
    main()
