#!/usr/bin/env python3
"""Frames of a 2D run from its checkpoints: the pressure (mmHg) on level 0 with every immersed
structure's nodes drawn over it, one panel per checkpoint (at most 16, evenly chosen).

    python3 scripts/plot_frames.py DIR [--vmin -20] [--vmax 140]   # writes DIR/frames.png

Run the scene with output.checkpoint_interval set (e.g. 480 steps for 16 frames of the 2D aortic
valve). Needs matplotlib, numpy and h5py (VALVEFLOW_VIZ=1 scripts/setup.sh installs h5py). Level 0
only: on a hierarchy the finer levels are not drawn.
"""
import argparse
import glob
import os
import sys

MMHG = 1333.224  # dyn/cm^2


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--vmin", type=float, default=-20.0)
    ap.add_argument("--vmax", type=float, default=140.0)
    args = ap.parse_args()
    try:
        import h5py
        import numpy as np
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"plot_frames: {e.name} is missing (VALVEFLOW_VIZ=1 scripts/setup.sh --no-build)", file=sys.stderr)
        return 3
    files = sorted(glob.glob(os.path.join(args.dir, "checkpoints", "chk_*.h5")))
    if not files:
        print(f"plot_frames: no checkpoints in {args.dir}/checkpoints", file=sys.stderr)
        return 2
    count = min(16, len(files))
    chosen = [files[round(i * (len(files) - 1) / max(1, count - 1))] for i in range(count)]
    cols = min(4, len(chosen))
    rows = -(-len(chosen) // cols)
    with h5py.File(chosen[0], "r") as f:
        g = f["geometry"].attrs
        lo, hi = g["prob_lo"], g["prob_hi"]
        n = g["domain_hi"] - g["domain_lo"] + 1
    if len(n) != 2:
        print("plot_frames: draws 2D runs only", file=sys.stderr)
        return 2
    aspect = (hi[1] - lo[1]) / (hi[0] - lo[0])
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 4.2 * aspect * rows + 0.8), squeeze=False)
    image = None
    for ax, path in zip(axes.flat, chosen):
        with h5py.File(path, "r") as f:
            p = f["fields/p/level_0"][:].reshape(n[1], n[0])
            image = ax.imshow(p / MMHG, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), cmap="RdBu_r",
                              vmin=args.vmin, vmax=args.vmax)
            for key in f["meta/arrays"]:
                if key.startswith("ib.") and key.endswith(".X"):
                    X = f["meta/arrays/" + key][:].reshape(-1, 2)
                    ax.plot(X[:, 0], X[:, 1], "k.", ms=1.5)
            ax.set_title(f"t = {float(f['meta'].attrs['time'][0]):.3f} s", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    for ax in list(axes.flat)[len(chosen):]:
        ax.axis("off")
    fig.colorbar(image, ax=axes.ravel().tolist(), shrink=0.7, label="pressure (mmHg)")
    out = os.path.join(args.dir, "frames.png")
    fig.savefig(out, dpi=80)
    print(f"plot_frames: wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
