#!/usr/bin/python3
"""Measured vs fitted bone trajectories of `facefarm fit`, in the style of
Kocoń & Emirsajłow (2011), Fig. 4/6: one panel per bone, its X, Y and Z offsets from
the neutral (face units, face frame: +X subject's left, -Y out of the face, +Z up) as
measured (dots) and as the fitted q̂ (lines), with the onset-to-apex segment shaded.

Inputs (written by `facefarm fit --plot`): --measured CSV `time_s,<bone>.x,...` and
--report CSV (bone,coordinate,...,t_d,t_s,u,...,t0_s,t1_s). Writes OUT (.png) and the
same name with .pdf. Uses Debian's matplotlib only.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = {"x": "tab:red", "y": "tab:green", "z": "tab:blue"}


def q_hat(t, t_d, t_s, u):
    """Eq. 2 with t_s the saturation duration (DESIGN.md section 3)."""
    t = min(max(t, 0.0), 1.0)
    if t <= t_d:
        return 0.0
    if t >= 1.0 - t_s:
        return u
    s = (t - t_d) / (1.0 - t_d - t_s)
    return u * (3 * s * s - 2 * s * s * s)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--measured", required=True)
    ap.add_argument("--report", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--title", default="")
    ap.add_argument("--bones", nargs="*", help="only these bones (default: all 21)")
    args = ap.parse_args()

    with open(args.measured, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = {h: [float(r[i]) for r in rows[1:]] for i, h in enumerate(header)}
    with open(args.report, newline="") as f:
        report = [r for r in csv.DictReader(f) if r["bone"] != "overall"]
    if not report:
        sys.exit(f"{args.report}: no coordinates")
    t0, t1 = float(report[0]["t0_s"]), float(report[0]["t1_s"])
    bones = list(dict.fromkeys(r["bone"] for r in report))
    if args.bones:
        bones = [b for b in bones if b in args.bones]
    params = {(r["bone"], r["coordinate"]): r for r in report}

    cols = 3
    nrows = (len(bones) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(11, 1.75 * nrows + 0.8), sharex=True, squeeze=False)
    t = data["time_s"]
    dense = [t[0] + (t[-1] - t[0]) * i / 400 for i in range(401)]
    for ax, bone in zip(axes.flat, bones):
        ax.axvspan(t0, t1, color="0.92", zorder=0)
        for c in "xyz":
            r = params[(bone, c)]
            td, ts, u = float(r["t_d"]), float(r["t_s"]), float(r["u"])
            ax.plot(t, data[f"{bone}.{c}"], ".", ms=2.5, color=COLOURS[c], alpha=0.55)
            fitted = [q_hat((tt - t0) / (t1 - t0), td, ts, u) for tt in dense]
            style = "-" if r["moving"] == "1" else ":"
            ax.plot(dense, fitted, style, lw=1.3, color=COLOURS[c],
                    label=f"{c}: $t_d$={td:.2f} $t_s$={ts:.2f} R²={float(r['r2']):.2f}")
        ax.axhline(0, color="0.8", lw=0.6, zorder=0)
        ax.set_title(bone, fontsize=8, pad=2)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.25)
        ax.legend(fontsize=5.5, loc="upper left", frameon=False, handlelength=1.2)  # "best" costs seconds
    for ax in axes.flat[len(bones):]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]", fontsize=8)
    for row in axes:
        row[0].set_ylabel("offset [face units]", fontsize=7)
    title = args.title + "   " if args.title else ""
    fig.suptitle(f"{title}dots = measured, lines = fitted q̂ (dotted: static), shaded = onset-to-apex segment; "
                 "x red, y green, z blue", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    base = os.path.splitext(args.out)[0]
    # Write to temporaries and rename, so a killed plot never looks finished.
    for ext in (".png", ".pdf"):
        tmp = f"{base}.tmp{os.getpid()}{ext}"
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, base + ext)
    print(f"wrote {base}.png and {base}.pdf")


if __name__ == "__main__":
    main()
