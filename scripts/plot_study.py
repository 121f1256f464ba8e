#!/usr/bin/env python3
"""Work-precision plot of a refinement study: wall time against the L2 error of each error field,
log-log, one marker per run labelled by its varied values.

    python3 scripts/plot_study.py DIR      # reads DIR/study.csv, writes DIR/work_precision.png
    python3 scripts/plot_study.py DIR1 DIR2 ... --out FILE.png [--fields u,p]
                                           # several studies (series) on one plot, lines named by DIR

`--fields` keeps only the named error fields (default: every field with an L2 column).

`valveflow study` calls it after writing DIR/study.csv (docs/cli.md). Exits with code 3 when
matplotlib is missing (pip install matplotlib), so that the caller can say so in one line.
"""
import csv
import math
import os
import sys

FIXED = ["status", "h", "cells", "steps", "wall_s", "max_div_u"]


def read_study(study_dir):
    with open(os.path.join(study_dir, "study.csv"), newline="") as f:
        reader = csv.DictReader(f)
        columns = reader.fieldnames or []
        rows = [r for r in reader if r["status"] == "ok"]
    # The varied keys come before the status column.
    keys = columns[: columns.index("status")]
    fields = [c[len("errors."):-len(".L2")] for c in columns if c.startswith("errors.") and c.endswith(".L2")]
    return keys, fields, rows


def main(argv):
    dirs, out, only = [], None, None
    args = iter(argv[1:])
    for a in args:
        if a == "--out":
            out = next(args, None)
            if out is None:
                dirs = []
                break
        elif a == "--fields":
            only = (next(args, None) or "").split(",")
        else:
            dirs.append(a)
    if not dirs or (len(dirs) > 1 and not out):
        print(__doc__, file=sys.stderr)
        return 2
    out = out or os.path.join(dirs[0], "work_precision.png")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_study.py: matplotlib is missing: pip install matplotlib", file=sys.stderr)
        return 3

    fig, ax = plt.subplots(figsize=(6.4, 4.8) if len(dirs) == 1 else (8, 6))
    plotted = False
    last_keys = []
    for study_dir in dirs:
        keys, fields, rows = read_study(study_dir)
        last_keys.append(keys[-1])
        series = os.path.basename(os.path.normpath(study_dir)) + ": " if len(dirs) > 1 else ""
        # One line per error field and per group of runs that share all varied values but the last (the
        # rows of a cartesian product run with the last key fastest); each marker labelled by that value.
        groups = []
        for r in rows:
            g = tuple(r[k] for k in keys[:-1])
            if not groups or groups[-1][0] != g:
                groups.append((g, []))
            groups[-1][1].append(r)
        for field in fields:
            if only and field not in only:
                continue
            for g, members in groups:
                points = []
                for r in members:
                    e, w = r["errors.%s.L2" % field], r["wall_s"]
                    if e and w and float(e) > 0 and float(w) > 0 and math.isfinite(float(e)):
                        points.append((float(e), float(w), r[keys[-1]]))
                if not points:
                    continue
                plotted = True
                label = series + "%s (L2)" % field + "".join(", %s=%s" % kv for kv in zip(keys[:-1], g))
                (line,) = ax.loglog([p[0] for p in points], [p[1] for p in points], "o-", label=label)
                for e, w, value in points:
                    ax.annotate(value, (e, w), textcoords="offset points", xytext=(5, 5), fontsize=8,
                                color=line.get_color())
    if not plotted:
        ax.text(0.5, 0.5, "no run reported an L2 error", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("L2 error")
    ax.set_ylabel("wall time [s]")
    ax.set_title("Work-precision, markers labelled by " + ", ".join(sorted(set(last_keys))))
    ax.grid(True, which="both", alpha=0.3)
    if plotted:
        ax.legend(fontsize=7 if len(dirs) > 1 else None)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
