#!/usr/bin/env python3
"""Draws a `penumbra accuracy` report: error against time on log axes, one series per knob
(each through the scene's own setting), the Pareto front and the chosen setting marked.

usage: accuracy_plot.py REPORT.json PLOT.png [--title TITLE]
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    report = json.load(open(argv[1]))
    title = argv[argv.index("--title") + 1] if "--title" in argv else report["scene"]
    metric = report["metric"]
    settings = [s for s in report["settings"] if "skipped" not in s]
    if not settings:
        print("accuracy_plot: no setting was rendered", file=sys.stderr)
        return 1
    base = next((s for s in settings if s["series"] == "base"), None)
    fig, ax = plt.subplots(figsize=(7, 4.6), dpi=110)
    series = []
    for s in settings:
        if s["series"] not in series and s["series"] != "base":
            series.append(s["series"])
    markers = "osD^v<>ph*"
    for k, name in enumerate(series):
        points = [s for s in settings if s["series"] == name]
        knob = name if name in points[0]["knobs"] else None
        # A knob's series passes through the base; the other hider's stands alone.
        if knob and base:
            points.append(base)
        key = knob or ("pixelsamples" if name == "uniform" else report["knobs"][0]["name"])
        points.sort(key=lambda s: s["time_s"])
        xs = [max(s["time_s"], 1e-4) for s in points]
        ys = [max(s[metric], 1e-6) for s in points]
        (line,) = ax.plot(xs, ys, marker=markers[k % len(markers)], ms=5, lw=1.2,
                          label=name.replace("_scale", " (x)") if name != "combined" else "combined knees")
        for s, x, y in zip(points, xs, ys):
            if s is base:
                continue
            v = s["knobs"].get(key)
            if v is not None and name != "combined":
                ax.annotate("%g" % v, (x, y), textcoords="offset points", xytext=(4, 3),
                            fontsize=7, color=line.get_color())
    if base:
        ax.plot([base["time_s"]], [max(base[metric], 1e-6)], "ks", ms=7, mfc="none",
                label="scene as written")
    front = sorted(report["pareto"], key=lambda s: s["time_s"])
    if front:
        ax.step([max(s["time_s"], 1e-4) for s in front], [max(s[metric], 1e-6) for s in front],
                where="post", color="0.3", lw=2, alpha=0.35, label="Pareto front")
    # The front of the scene's own hider alone (indices into the settings).
    own = report.get("pareto_" + report["hider"], [])
    if own and sorted(own) != sorted(s["index"] for s in front):
        pts = sorted((report["settings"][i] for i in own), key=lambda s: s["time_s"])
        ax.step([max(s["time_s"], 1e-4) for s in pts], [max(s[metric], 1e-6) for s in pts],
                where="post", color="0.3", lw=1.2, ls=":", alpha=0.7,
                label="Pareto front, %s only" % report["hider"])
    target = report.get("target")
    if target:
        ax.axhline(target["value"], color="crimson", ls="--", lw=1, label="target %s %g" % (metric, target["value"]))
    chosen = report.get("chosen")
    if chosen:
        ax.plot([chosen["time_s"]], [chosen[metric]], "*", color="crimson", ms=14, label="chosen")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("render time (s)")
    ax.set_ylabel("%s against the %s reference" % (metric.upper(), report["reference"]["kind"]))
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
