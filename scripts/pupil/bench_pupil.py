#!/usr/bin/env python3
"""pupil-apriltags (an independent build of libapriltag with its Python binding) timed on the same
PNG frames as `marker-detector bench --images DIR`, with the same detector settings (tag36h11,
decimate 2, sigma 0, refine edges, decode sharpening 0.25; pupil fixes max_hamming at 2, as ours),
three passes over the frames per thread count. The frames are loaded as 8-bit gray before timing.

Usage: bench_pupil.py FRAMES_DIR OUT_JSON
"""
import glob
import json
import os
import sys
import time

import numpy as np
import pupil_apriltags
from PIL import Image


def quantiles(v):
    """The quantiles of assist-stats (linear between neighbouring ranks: numpy's default)."""
    return {"median": float(np.quantile(v, 0.5)), "p10": float(np.quantile(v, 0.1)), "p90": float(np.quantile(v, 0.9))}


def main():
    frames_dir, out = sys.argv[1], sys.argv[2]
    files = sorted(glob.glob(os.path.join(frames_dir, "*.png")))
    if not files:
        sys.exit(f"bench_pupil: no PNG frames in {frames_dir}")
    images = [np.ascontiguousarray(np.asarray(Image.open(f).convert("L"), dtype=np.uint8)) for f in files]
    result = {"frames": len(images), "width": images[0].shape[1], "height": images[0].shape[0],
              "pupil_apriltags": getattr(pupil_apriltags, "__version__", "unknown")}
    for threads in (1, 2):
        det = pupil_apriltags.Detector(families="tag36h11", nthreads=threads, quad_decimate=2.0, quad_sigma=0.0,
                                       refine_edges=1, decode_sharpening=0.25)
        ms, tags = [], 0
        for _ in range(3):
            for img in images:
                t0 = time.perf_counter()
                tags += len(det.detect(img))
                ms.append((time.perf_counter() - t0) * 1e3)
        result[f"detect_ms_{threads}_thread{'s' if threads > 1 else ''}"] = quantiles(ms)
        result[f"tags_per_frame_{threads}"] = tags / (3 * len(images))
    with open(out, "w", encoding="utf-8") as f:
        json.dump(result, f, indent=2)
        f.write("\n")
    print(f"pupil-apriltags: {result['detect_ms_1_thread']['median']:.2f} ms per frame (1 thread), "
          f"{result['detect_ms_2_threads']['median']:.2f} ms (2 threads), {result['tags_per_frame_1']:.2f} tags per frame")


if __name__ == "__main__":
    main()
