#!/usr/bin/python3
"""Plot facefarm bone trajectories like Kocoń & Emirsajłow (2011), Fig. 3, 4, 6, 7.

Input: the CSV of `facefarm trajectory SCENE --csv FILE` (or
renderer/farm/trajectory_export.h): `time_s,<bone>.x,<bone>.y,<bone>.z,...`, offsets
from rest in face units (1 = inter-pupillary distance), face frame (+X subject's
left, -Y out of the face, +Z up). Optionally the per-segment table
(`--segments FILE`: segment,kind,from,to,...,t_d,t_s,u) for segment boundaries,
labels and the choice of bones.

Output (--out): a file name with an image extension (trajectory.png, fig.pdf, fig.svg)
writes that one file; a prefix without one (plots/trajectory) writes PREFIX.png and
PREFIX.pdf.

Modes:
  default      one panel per coordinate (x, y, z); each bone pair in one colour,
               subject's left solid, right dashed (asymmetry shows as a gap), midline
               dotted (Fig. 6, 7). The right side's X is mirrored (+ = outward on
               both sides) so symmetric motion overlays; --raw-x turns that off.
  --annotate B.C   one coordinate over segment SEG (default 0) in normalised time,
               with the delay t_d, movement t_c and saturation t_s shaded (Fig. 3).
  --overlay BONE...  with several CSVs (the points of a sweep): one row per bone, one
               panel per coordinate, every CSV in its own colour, labelled by --labels,
               so timing differences between the points are seen side by side.
  --column B.C with several CSVs: that coordinate from each CSV overlaid, labelled by
               --labels (Fig. 4: the same coordinate for different t_d, t_s, u).

Uses matplotlib from Debian (python3-matplotlib); no network, no other packages.
"""
import argparse
import csv
import os
import socket
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COORDS = ("x", "y", "z")
COORD_TITLES = {"x": "X (lateral, + = subject's left)",
                "x_mirrored": "X lateral (+ = outward on both sides)", "y": "Y (depth, - = out of the face)",
                "z": "Z (vertical, + = up)"}


def read_trajectory(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or rows[0][0] != "time_s":
        sys.exit(f"{path}: expected a trajectory CSV with a time_s column first")
    header = rows[0]
    data = {name: [] for name in header}
    for row in rows[1:]:
        for name, value in zip(header, row):
            data[name].append(float(value))
    return header, data


def read_segments(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def side_of(bone):
    if bone.endswith(".l"):
        return "left"
    if bone.endswith(".r"):
        return "right"
    return "midline"


def base_of(bone):
    return bone[:-2] if bone.endswith((".l", ".r")) else bone


def bones_in(header):
    out = []
    for col in header[1:]:
        bone = col.rsplit(".", 1)[0]
        if bone not in out:
            out.append(bone)
    return out


def peak(data, bone):
    return max(max(abs(v) for v in data[f"{bone}.{c}"]) for c in COORDS)


def choose_bases(header, data, segments, wanted):
    """Bone bases to draw: --bones (bases or full names), else the most active ones:
    the two largest per region when the segment table says the regions, else four."""
    bones = bones_in(header)
    if wanted:
        chosen = [b for b in bones if b in wanted or base_of(b) in wanted]
        if not chosen:
            sys.exit(f"none of {wanted} is in the CSV (it has {', '.join(bones)})")
        return list(dict.fromkeys(base_of(b) for b in chosen))
    bases = list(dict.fromkeys(base_of(b) for b in bones))
    activity = {b: max(peak(data, x) for x in bones if base_of(x) == b) for b in bases}
    if segments:
        region = {base_of(r["bone"]): r["region"] for r in segments}
        out = []
        for reg in ("eyes", "mouth"):
            ranked = sorted((b for b in bases if region.get(b) == reg), key=lambda b: -activity[b])
            out += ranked[:2]
        return [b for b in out if activity[b] > 0]
    return sorted(bases, key=lambda b: -activity[b])[:4]


def segment_spans(segments):
    spans = {}
    for r in segments:
        i = int(r["segment"])
        spans[i] = (float(r["start_s"]), float(r["duration_s"]), r["from"], r["to"], r["kind"])
    return [spans[i] for i in sorted(spans)]


def draw_segments(ax, spans, label):
    for k, (start, dur, a, b, kind) in enumerate(spans):
        if k:
            ax.axvline(start, color="0.75", lw=0.8, zorder=0)
        if label:
            text = "hold" if kind == "hold" else f"{a}\u2192{b}"
            ax.text(start + dur / 2, 1.0, text, transform=ax.get_xaxis_transform(), ha="center",
                    va="bottom", fontsize=7, color="0.35")


IMAGE_EXTENSIONS = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps")


def save(fig, out):
    # "trajectory.png" is the file the user named; "trajectory" is a prefix for both formats.
    # Each goes through a hidden, host- and pid-tagged temporary and a rename, as facefarm writes
    # every file: a killed plot never leaves an image that looks finished.
    files = [out] if out.lower().endswith(IMAGE_EXTENSIONS) else [out + ".png", out + ".pdf"]
    for final in files:
        head, tail = os.path.split(final)
        tmp = os.path.join(head, f".{tail}.tmp-{socket.gethostname().split('.')[0]}-{os.getpid()}")
        try:
            fig.savefig(tmp, format=os.path.splitext(final)[1][1:].lower(), dpi=100)
            os.replace(tmp, final)
        finally:
            if os.path.exists(tmp):
                os.remove(tmp)
    plt.close(fig)
    print("wrote " + " and ".join(files))


def plot_panels(args, header, data, segments):
    bases = choose_bases(header, data, segments, args.bones)
    bones = bones_in(header)
    t = data["time_s"]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    style = {"left": "-", "right": "--", "midline": ":"}
    spans = segment_spans(segments) if segments else []
    for ax, c in zip(axes, COORDS):
        for i, base in enumerate(bases):
            for bone in bones:
                if base_of(bone) != base:
                    continue
                side = side_of(bone)
                values = data[f"{bone}.{c}"]
                if c == "x" and side == "right" and not args.raw_x:
                    # Mirror the right side so symmetric motion overlays exactly and
                    # an asymmetry shows as a gap between solid and dashed.
                    values = [-v for v in values]
                ax.plot(t, values, style[side], color=colours[i % len(colours)], lw=1.4,
                        label=f"{bone}")
        ax.axhline(0, color="0.85", lw=0.8, zorder=0)
        draw_segments(ax, spans, label=True)
        ax.set_title(COORD_TITLES["x_mirrored" if c == "x" and not args.raw_x else c], fontsize=9, pad=14 if spans else 6)
        ax.set_xlabel("time [s]")
        ax.grid(alpha=0.25)
    axes[0].set_ylabel("offset from rest [face units]")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 10), fontsize=8, frameon=False)
    if args.title:
        fig.suptitle(args.title + "   (solid = subject's left, dashed = right, dotted = midline)", fontsize=10)
    fig.tight_layout(rect=(0, 0.1, 1, 0.95))
    save(fig, args.out)


def plot_annotated(args, header, data, segments):
    col = args.annotate
    if col not in data:
        sys.exit(f"{col} is not a column of the CSV")
    if not segments:
        sys.exit("--annotate needs --segments (for t_d, t_s of the segment)")
    bone, c = col.rsplit(".", 1)
    row = next((r for r in segments if r["bone"] == bone and r["coordinate"] == c
                and int(r["segment"]) == args.segment), None)
    if row is None:
        sys.exit(f"no segment {args.segment} for {col} in the segment table")
    start, dur = float(row["start_s"]), float(row["duration_s"])
    t_d, t_s, u, alpha = float(row["t_d"]), float(row["t_s"]), float(row["u"]), float(row["alpha"])
    x0 = float(row["start"])
    pts = [((tt - start) / dur, v) for tt, v in zip(data["time_s"], data[col]) if start <= tt <= start + dur]
    fig, ax = plt.subplots(figsize=(6, 3.4))
    ax.axvspan(0, t_d, color="tab:blue", alpha=0.12, label=f"delay $t_d$ = {t_d:g}")
    ax.axvspan(t_d, 1 - t_s, color="tab:green", alpha=0.10, label=f"movement $t_c$ = {1 - t_d - t_s:g}")
    ax.axvspan(1 - t_s, 1, color="tab:red", alpha=0.12, label=f"saturation $t_s$ = {t_s:g}")
    ax.plot([p[0] for p in pts], [p[1] for p in pts], color="k", lw=1.6, label=col)
    ax.axhline(x0 + alpha * u, color="0.5", lw=0.8, ls="--")
    ax.text(0.01, x0 + alpha * u, f" start + \u03b1u = {x0 + alpha * u:.3g}", va="top", fontsize=8, color="0.3")
    ax.set_xlim(0, 1)
    ax.set_xlabel("normalised segment time t")
    ax.set_ylabel("offset [face units]")
    ax.set_title(args.title or f"{col}: {row['from']}\u2192{row['to']}", fontsize=10)
    ax.legend(fontsize=8, loc="center right")
    ax.grid(alpha=0.25)
    fig.tight_layout()
    save(fig, args.out)


def plot_family(args, csvs):
    labels = args.labels or [p for p in args.csv]
    if len(labels) != len(csvs):
        sys.exit("--labels needs one label per CSV")
    fig, ax = plt.subplots(figsize=(6, 3.4))
    for (header, data), label in zip(csvs, labels):
        if args.column not in data:
            sys.exit(f"{args.column} is not a column of every CSV")
        ax.plot(data["time_s"], data[args.column], lw=1.5, label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("offset [face units]")
    ax.set_title(args.title or args.column, fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.25)
    fig.tight_layout()
    save(fig, args.out)


def plot_overlay(args, csvs):
    labels = args.labels or [p for p in args.csv]
    if len(labels) != len(csvs):
        sys.exit("--labels needs one label per CSV")
    bones = args.overlay
    for header, data in csvs:
        for bone in bones:
            if f"{bone}.x" not in data:
                sys.exit(f"{bone} is not in every CSV (it has {', '.join(bones_in(header))})")
    fig, axes = plt.subplots(len(bones), 3, figsize=(12, 2.6 * len(bones) + 0.8), sharex=True, squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for row, bone in enumerate(bones):
        for col, c in enumerate(COORDS):
            ax = axes[row][col]
            for i, ((header, data), label) in enumerate(zip(csvs, labels)):
                ax.plot(data["time_s"], data[f"{bone}.{c}"], color=colours[i % len(colours)], lw=1.4,
                        label=label)
            ax.axhline(0, color="0.85", lw=0.8, zorder=0)
            ax.set_title(f"{bone}  {COORD_TITLES[c]}", fontsize=9)
            ax.grid(alpha=0.25)
            if row == len(bones) - 1:
                ax.set_xlabel("time [s]")
        axes[row][0].set_ylabel("offset [face units]")
    handles, labs = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labs, loc="lower center", ncol=min(len(labs), 6), fontsize=8, frameon=False)
    if args.title:
        fig.suptitle(args.title, fontsize=10)
    fig.tight_layout(rect=(0, 0.06 + 0.02 * ((len(labs) - 1) // 6), 1, 0.96))
    save(fig, args.out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", nargs="+", help="trajectory CSV file(s)")
    p.add_argument("--segments", help="per-segment table CSV (write_segment_table_csv)")
    p.add_argument("--out", required=True, help="output file (.png, .pdf, .svg, ...) or a prefix: PREFIX.png and PREFIX.pdf")
    p.add_argument("--title", default="")
    p.add_argument("--bones", nargs="*", help="bone bases (lip.corner) or names (lip.corner.l) to draw")
    p.add_argument("--raw-x", action="store_true",
                   help="draw X as is (default: the right side's X is mirrored, + = outward)")
    p.add_argument("--annotate", help="Fig. 3 mode: BONE.C to draw with its t_d / t_c / t_s phases")
    p.add_argument("--segment", type=int, default=0, help="segment for --annotate (default 0)")
    p.add_argument("--column", help="Fig. 4 mode: BONE.C to overlay from several CSVs")
    p.add_argument("--labels", nargs="*", help="labels of the CSVs in --column and --overlay mode")
    p.add_argument("--overlay", nargs="+", help="sweep mode: bones (full names) to overlay from several CSVs")
    args = p.parse_args()
    csvs = [read_trajectory(path) for path in args.csv]
    segments = read_segments(args.segments) if args.segments else []
    if args.overlay:
        plot_overlay(args, csvs)
    elif args.column:
        plot_family(args, csvs)
    elif len(csvs) != 1:
        sys.exit("several CSVs are only drawn together with --column")
    elif args.annotate:
        plot_annotated(args, *csvs[0], segments)
    else:
        plot_panels(args, *csvs[0], segments)


if __name__ == "__main__":
    main()
