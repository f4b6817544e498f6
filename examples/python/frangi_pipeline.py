#!/usr/bin/python3
"""A small tour of the strand module: list the devices, run Frangi on one
image, then stream frames through a pipeline with two frames in flight.

  PYTHONPATH=build/python /usr/bin/python3 examples/python/frangi_pipeline.py [IMAGE] [--backend cpu]

IMAGE is any 8/16-bit or float grey or colour picture scikit-image can read
(default: a generated one).
"""

import argparse

import numpy as np

import strand


def generated(width=320, height=240):
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    d = np.abs(y - (0.5 * height + 25 * np.sin(x / 30.0)))
    return (0.2 + 0.6 * np.exp(-d * d / 4.5)).astype(np.float32)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("image", nargs="?")
    ap.add_argument("--backend", default="cpu", help="cpu | vulkan | opencl | auto")
    args = ap.parse_args()

    print(f"strand {strand.__version__}")
    for d in strand.devices():
        print(f"  {d.backend} #{d.index}: {d.name} ({d.api})")
    dev = strand.Device(args.backend)
    print(f"running on {dev}")

    if args.image:
        from skimage import io
        img = io.imread(args.image)  # uint8 / uint16 arrays go in as they are
    else:
        img = generated()

    r = strand.frangi(img, device=dev, sigmas=[1.5, 2.0, 3.0], c="auto", blur=strand.BlurParams(sigma=1.5))
    v = r["vesselness"]
    print(f"frangi: {v.shape[1]}x{v.shape[0]}, max V {v.max():.3f}, "
          f"{(v > 0.2 * v.max()).mean() * 100:.1f}% of pixels above 0.2 max; timings {r['timings']}")

    h, w = v.shape
    frames = [np.roll(img, 3 * k, axis=1) for k in range(10)]  # a moving "video"
    p = strand.Pipeline(dev, w, h, stages=[strand.FrangiParams(sigmas=[2.0], c="auto")],
                        readback=["vesselness"], frames_in_flight=2)
    pending = []
    for f in frames:
        if len(pending) == 2:  # frame t+1 computes while frame t is used
            res = p.wait(pending.pop(0))
            print(f"frame {res['frame']}: max V {res['outputs']['vesselness'].max():.3f}, "
                  f"{res['latency_ms']:.1f} ms")
        pending.append(p.submit(f))
    for fid in pending:
        res = p.wait(fid)
        print(f"frame {res['frame']}: max V {res['outputs']['vesselness'].max():.3f}, {res['latency_ms']:.1f} ms")
    for s in p.latency():
        print(f"latency {s['path']}: median {s['median_ms']:.2f} ms over {s['frames']} frames")


if __name__ == "__main__":
    main()
