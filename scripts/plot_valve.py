#!/usr/bin/env python3
"""The records of a valve run over the beat, as the paper's Figs. 9, 14 and 16 show them: the flow rate
through the valve, the pressures up- and downstream of it and at the boundary models (mmHg), the volume
through it, and the stretch range of each fiber family.

    python3 scripts/plot_valve.py DIR     # reads DIR/timeseries.csv, writes DIR/valve.png

A valve scene (keys valve.*, docs/valves.md) calls it at the end of a run that finished. Exits with
code 3 when matplotlib is missing (apt-get install python3-matplotlib), so that the caller can say so in
one line; with code 2 when DIR/timeseries.csv has no valve columns.
"""
import csv
import os
import sys

MMHG = 1333.224  # dyn/cm^2


def read_columns(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        data = {h: [] for h in header}
        for row in reader:
            if len(row) != len(header):
                continue  # a row cut by an interruption
            for h, v in zip(header, row):
                try:
                    data[h].append(float(v))
                except ValueError:
                    data[h].append(float("nan"))
    return header, data


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    run_dir = argv[1]
    header, data = read_columns(os.path.join(run_dir, "timeseries.csv"))
    if "valve_flow_rate" not in data:
        print(f"plot_valve: {run_dir}/timeseries.csv has no valve_flow_rate column", file=sys.stderr)
        return 2
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_valve: matplotlib is missing (apt-get install python3-matplotlib)", file=sys.stderr)
        return 3

    t = data["t"]
    stretch = sorted({h[: -len("_stretch_min")] for h in header if h.endswith("_stretch_min")})
    panels = 4 if stretch else 3
    fig, axes = plt.subplots(panels, 1, figsize=(7, 2.3 * panels), sharex=True)

    ax = axes[0]
    ax.plot(t, data["valve_flow_rate"], color="C0")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_ylabel("flow rate Q\n(cm³/s; 2D: cm²/s)")
    ax.set_title(os.path.basename(os.path.normpath(run_dir)))

    ax = axes[1]
    ax.plot(t, [p / MMHG for p in data["valve_p_upstream"]], label="upstream", color="C1")
    ax.plot(t, [p / MMHG for p in data["valve_p_downstream"]], label="downstream", color="C2")
    for h in header:
        if h.endswith("_model_value"):
            face = h[: -len("_model_value")]
            ax.plot(t, [p / MMHG for p in data[h]], ls="--", lw=1, label=f"{face} model")
        if h.endswith("_model_P_Wk"):
            face = h[: -len("_model_P_Wk")]
            ax.plot(t, [p / MMHG for p in data[h]], ls=":", lw=1, label=f"{face} P_Wk")
    ax.set_ylabel("pressure (mmHg)")
    ax.legend(fontsize=7, loc="best")

    ax = axes[2]
    ax.plot(t, data["valve_volume"], color="C3")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_ylabel("volume ∫Q dt\n(cm³; 2D: cm²)")

    if stretch:
        ax = axes[3]
        for k, s in enumerate(stretch):
            lo, hi = data[s + "_stretch_min"], data[s + "_stretch_max"]
            ax.fill_between(t, lo, hi, alpha=0.3, color=f"C{k}", label=s)
        ax.axhline(1, color="0.6", lw=0.8)
        ax.set_ylabel("fiber stretch\n(min–max)")
        ax.legend(fontsize=7, loc="best")
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    out = os.path.join(run_dir, "valve.png")
    fig.savefig(out, dpi=110)
    print(f"plot_valve: wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
