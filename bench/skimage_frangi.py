"""Times scikit-image's single-scale Frangi filter for strand_bench.

Usage: /usr/bin/python3 skimage_frangi.py IMAGE.png SIGMA RUNS

Reads the 8-bit scene strand_bench wrote, converts it to float32 in [0,1]
(as the engine's toGrey does), runs
skimage.filters.frangi(img, sigmas=[SIGMA], black_ridges=False) once untimed
and then RUNS times, and prints one JSON object on stdout:
{"median_ms", "p90_ms", "runs", "skimage", "numpy", "python", "width", "height"}.
"""
import json
import platform
import sys
import time
import warnings

import numpy as np
import skimage
import skimage.io
from skimage.filters import frangi


def main():
    path, sigma, runs = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    img = skimage.io.imread(path)
    if img.ndim != 2 or img.dtype != np.uint8:
        raise SystemExit(f"{path}: expected an 8-bit grey image, got {img.dtype} {img.shape}")
    img = img.astype(np.float32) / 255.0
    warnings.simplefilter("ignore")  # 0.19 warns about future defaults
    frangi(img, sigmas=[sigma], black_ridges=False)  # warm-up
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        frangi(img, sigmas=[sigma], black_ridges=False)
        times.append((time.perf_counter() - t0) * 1000.0)
    times.sort()
    p90 = times[min(len(times) - 1, int(0.9 * len(times)))]
    print(json.dumps({
        "median_ms": times[len(times) // 2],
        "p90_ms": p90,
        "runs": runs,
        "skimage": skimage.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
        "width": int(img.shape[1]),
        "height": int(img.shape[0]),
    }))


if __name__ == "__main__":
    main()
