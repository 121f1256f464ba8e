#!/usr/bin/env python3
"""Stability map of the explicit IB step: the largest stable Δt (found by bisection) against the
stiffness, one line per grid and structure, with the estimate of ib/Stability.h (its constants as the
bench wrote them, column C) as dashed lines.

    build/bench/bench_ib_stability stab.csv      # the measurements
    python3 scripts/plot_stability.py stab.csv docs/plots/ib_stability.png

Exits with code 3 when matplotlib is missing.
"""
import csv
import sys


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_stability.py: matplotlib is missing (apt install python3-matplotlib)", file=sys.stderr)
        return 3
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    structures = sorted({r["structure"] for r in rows})
    cols = min(3, len(structures))
    rows_n = (len(structures) + cols - 1) // cols
    fig, grid = plt.subplots(rows_n, cols, figsize=(5.5 * cols, 4.6 * rows_n), squeeze=False)
    axes = [a for row in grid for a in row]
    for a in axes[len(structures):]:
        a.set_visible(False)
    label = {"membrane": "membrane tension T (dyn/cm)", "fiber": "fiber bending stiffness K_b (dyn cm²)",
             "shell": "3D membrane tension T (dyn/cm)", "wall": "target stiffness k_t (line with springs)",
             "targets": "target stiffness k_t (line of targets)", "held_shell": "3D target stiffness k_t (shell)"}
    for ax, s in zip(axes, structures):
        series = sorted({(int(r["n"]), r.get("mu", "")) for r in rows if r["structure"] == s})
        for n, mu in series:
            rs = sorted((r for r in rows if r["structure"] == s and int(r["n"]) == n and r.get("mu", "") == mu),
                        key=lambda r: float(r["stiffness"]))
            k = [float(r["stiffness"]) for r in rs]
            dims = "³" if s in ("shell", "held_shell") else "²"
            tag = f"{n}{dims}" + (f", μ = {mu}" if mu else "")
            style = "o-" if mu in ("", "0.1") else "s:"
            line = ax.loglog(k, [float(r["measured"]) for r in rs], style, label=f"{tag} measured")[0]
            ax.loglog(k, [float(r["C"]) * float(r["estimate_c1"]) for r in rs], "--", color=line.get_color(),
                      label=f"{tag} estimate")
        ax.set_xlabel(label.get(s, s + " stiffness"))
        ax.set_ylabel("largest stable Δt (s)")
        ax.set_title(s)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main())
