#!/usr/bin/env python3
"""Centre-line profiles of the 2D lid-driven cavity against Ghia, Ghia & Shin (1982).

The runs are `valveflow run drivers/scenes/lid_cavity_2d.toml --set fluid.mu=1/RE --set grid.n=N
--set time.end=150 --out DIR/cav_ReRE_nN`. `--collect DIR...` gathers their probe_u_vertical.csv and
probe_v_horizontal.csv into lid_cavity_profiles.csv (beside this script); then the script computes,
from that file, the largest and RMS deviation from Ghia's Table I (u on x = 1/2) and Table II (v on
y = 1/2) at their stations inside the cavity (profiles interpolated linearly, as the lid_cavity runner
does; Re 400's misprinted v at x = 0.9063 left out), prints the markdown table of docs/verification.md,
writes lid_cavity_ghia.csv and plots lid_cavity_profiles.png.

Usage: python3 docs/plots/plot_lid_cavity.py [--collect RUN_DIR...]
"""
import csv
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(os.path.dirname(here))
profiles_csv = os.path.join(here, "lid_cavity_profiles.csv")


def read_ghia(name):
    rows, header = [], None
    with open(os.path.join(root, "regression_data", name)) as f:
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            if header is None:
                header = line.strip().split(",")
                continue
            rows.append([float(v) for v in line.split(",")])
    return {int(h[2:]): ([r[0] for r in rows], [r[k] for r in rows]) for k, h in enumerate(header) if k > 0}


def interp(z, f, z0):
    k = 1
    while k + 1 < len(z) and z[k] < z0:
        k += 1
    a = (z0 - z[k - 1]) / (z[k] - z[k - 1])
    return (1 - a) * f[k - 1] + a * f[k]


def collect(dirs):
    with open(profiles_csv, "w", newline="") as out:
        w = csv.writer(out)
        w.writerow(["Re", "n", "line", "s", "value"])
        for d in dirs:
            m = re.search(r"Re(\d+)_n(\d+)", d)
            re_, n = int(m.group(1)), int(m.group(2))
            for line, fname in (("u", "probe_u_vertical.csv"), ("v", "probe_v_horizontal.csv")):
                with open(os.path.join(d, fname)) as f:
                    for row in list(csv.reader(f))[1:]:
                        w.writerow([re_, n, line, row[0], row[1]])


if len(sys.argv) > 1 and sys.argv[1] == "--collect":
    collect(sys.argv[2:])

prof = {}  # (Re, n, line) -> ([s], [value])
with open(profiles_csv) as f:
    for r in csv.DictReader(f):
        s, v = prof.setdefault((int(r["Re"]), int(r["n"]), r["line"]), ([], []))
        s.append(float(r["s"]))
        v.append(float(r["value"]))
ghia = {"u": read_ghia("ghia1982_u_vertical_centerline.csv"), "v": read_ghia("ghia1982_v_horizontal_centerline.csv")}


def deviation(re_, n, line):
    zs, ref = ghia[line][re_]
    z, f = prof[(re_, n, line)]
    d = [abs(interp(z, f, s) - g) for s, g in zip(zs, ref)
         if 0 < s < 1 and not (line == "v" and re_ == 400 and abs(s - 0.9063) < 1e-6)]
    return max(d), math.sqrt(sum(x * x for x in d) / len(d))


res = sorted({(k[0], k[1]) for k in prof})
print("| Re | grid | u max | u RMS | v max | v RMS |")
print("|---|---|---|---|---|---|")
with open(os.path.join(here, "lid_cavity_ghia.csv"), "w", newline="") as out:
    w = csv.writer(out)
    w.writerow(["Re", "n", "u_max_dev", "u_rms_dev", "v_max_dev", "v_rms_dev"])
    for re_, n in res:
        um, ur = deviation(re_, n, "u")
        vm, vr = deviation(re_, n, "v")
        w.writerow([re_, n, f"{um:.5f}", f"{ur:.5f}", f"{vm:.5f}", f"{vr:.5f}"])
        print(f"| {re_} | {n}² | {um:.4f} | {ur:.4f} | {vm:.4f} | {vr:.4f} |")
# Observed order of the deviation between consecutive grids of one Re.
for re_ in sorted({r for r, _ in res}):
    ns = sorted(n for r, n in res if r == re_)
    for a, b in zip(ns, ns[1:]):
        orders = []
        for line in ("u", "v"):
            for k in (0, 1):
                ea, eb = deviation(re_, a, line)[k], deviation(re_, b, line)[k]
                orders.append(math.log(ea / eb) / math.log(b / a))
        print(f"Re {re_}, {a}->{b}: order u max {orders[0]:.2f} rms {orders[1]:.2f}, "
              f"v max {orders[2]:.2f} rms {orders[3]:.2f}")

res_list = sorted({r for r, _ in res})
fig, axes = plt.subplots(2, len(res_list), figsize=(4.2 * len(res_list), 8), squeeze=False)
styles = {32: ":", 64: "--", 128: "-", 256: "-."}
for j, re_ in enumerate(res_list):
    for i, line in enumerate(("u", "v")):
        ax = axes[i][j]
        for n in sorted(n for r, n in res if r == re_):
            z, f = prof[(re_, n, line)]
            if line == "u":
                ax.plot(f, z, styles.get(n, "-"), label=f"{n}²")
            else:
                ax.plot(z, f, styles.get(n, "-"), label=f"{n}²")
        zs, ref = ghia[line][re_]
        if line == "u":
            ax.plot(ref, zs, "ko", mfc="none", label="Ghia et al. 1982")
            ax.set_xlabel("u(x = ½, y)")
            ax.set_ylabel("y")
        else:
            ax.plot(zs, ref, "ko", mfc="none", label="Ghia et al. 1982")
            ax.set_xlabel("x")
            ax.set_ylabel("v(x, y = ½)")
        ax.set_title(f"Re {re_}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(here, "lid_cavity_profiles.png"), dpi=110)
