#!/usr/bin/python3
"""Closed loop on pixels: render an emotion with facefarm, track the rendered frames with
an off-the-shelf 68-point detector (scripts/face-api/detect), fit the trajectory model
to the tracks (facefarm fit), and compare the recovered t_d, t_s with the rendered ones.

    scripts/fit_closed_loop.py [--emotion joy] [--res 256] [--spp 8] [--out DIR]

The detector sees 2D pixels only: the tracks go to `facefarm fit` as an OpenFace CSV
whose X, Y are the pixel coordinates (x right, y down) and Z = 0 (the camera looks
straight at the face, the head does not move), so only the X (lateral) and Z
(vertical) coordinates can be recovered; Y (depth) is flat. Writes DIR/closed_loop.png
(recovered vs rendered t_d and t_s), DIR/fit.png (measured vs fitted), DIR/compare.csv.
Slow (renders ~37 frames): run with nice -n 10; not a CI test.
"""
import argparse
import csv
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def run(cmd, **kw):
    print("+", " ".join(cmd), flush=True)
    return subprocess.run(cmd, check=True, **kw)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--emotion", default="joy")
    ap.add_argument("--scene", default="", help="a neutral -> EMOTION (1 s) -> hold scene; default "
                    "scenes/emotions/EMOTION.toml (built-in head); scenes/ict.toml works too")
    ap.add_argument("--reuse", action="store_true", help="keep the frames and tracks of an earlier run in --out")
    ap.add_argument("--set", action="append", default=[], help="extra scene overrides key=value")
    ap.add_argument("--res", type=int, default=256)
    ap.add_argument("--spp", type=int, default=8)
    ap.add_argument("--focal", type=float, default=110, help="camera focal length, mm (frames the face)")
    ap.add_argument("--out", default=os.path.join(ROOT, "output", "closed_loop"))
    ap.add_argument("--facefarm", default=os.path.join(os.environ.get("FACEFARM_BUILD_DIR", os.path.join(ROOT, "build")),
                                                       "renderer", "facefarm"))
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    scene = args.scene or os.path.join(ROOT, "scenes", "emotions", f"{args.emotion}.toml")
    extra = []
    for kv in args.set + ([f"animation.timeline[0].to={args.emotion}"] if args.scene else []):
        extra += ["--set", kv]
    fps, onset_frames, last = 24, 24, 36  # the emotion scenes: 1 s onset at 24 fps, then a hold

    # 1. Render neutral -> emotion (onset and the start of the hold), with previews.
    tracks = os.path.join(args.out, "tracks_openface.csv")
    reuse = args.reuse and os.path.exists(tracks)
    if not reuse:
        run([args.facefarm, "render", scene, "--frames", f"0-{last}", "--res", f"{args.res}x{args.res}",
             "--spp", str(args.spp), "--out", os.path.join(args.out, "render"),
             "--set", f"camera.focal_length={args.focal}", "--set", "output.shot=loop"] + extra)
    shot = os.path.join(args.out, "render", "loop")
    pngs = [os.path.join(shot, f"frame.{f:04d}.png") for f in range(last + 1)]
    # The rendered truth: t_d, t_s, u per bone coordinate of segment 0.
    truth = {(r["bone"], r["coordinate"]): r for r in csv.DictReader(open(os.path.join(shot, "trajectory_segments.csv")))
             if r["segment"] == "0"}

    # 2. Track the frames.
    if not reuse:
        out = run([os.path.join(HERE, "face-api", "detect")] + pngs, capture_output=True, text=True).stdout
        faces = [json.loads(line) for line in out.splitlines() if line.strip()]
        with open(tracks, "w") as f:
            cols = ["frame", "face_id", "timestamp", "confidence", "success"]
            cols += [f"{a}_{i}" for a in ("X", "Y", "Z") for i in range(68)]
            f.write(", ".join(cols) + "\n")
            for k, face in enumerate(faces):
                d = face["face"]
                pts = d["landmarks"] if d else [[0, 0]] * 68
                row = [k + 1, 0, k / fps, d["score"] if d else 0, 1 if d else 0]
                row += [p[0] for p in pts] + [p[1] for p in pts] + [0] * 68
                f.write(", ".join(str(v) for v in row) + "\n")

    # 3. Fit the onset segment (given: 0 .. 1 s).
    report = os.path.join(args.out, "report.csv")
    # The detector's face score is not a tracking confidence: keep every face found.
    run([args.facefarm, "fit", tracks, "--emotion", f"{args.emotion}_fit", "--segment", f"0,{onset_frames / fps}",
         "--min-confidence", "0.2",
         "--out", os.path.join(args.out, "fitted.toml"), "--report", report, "--plot", os.path.join(args.out, "fit.png")])
    fitted = {(r["bone"], r["coordinate"]): r for r in csv.DictReader(open(report)) if r["bone"] != "overall"}

    # 4. Compare on the coordinates the camera sees (x, z) that move by >= 2 px.
    rows = []
    for key, f in fitted.items():
        t = truth[key]
        if key[1] == "y" or f["moving"] != "1" or abs(float(t["u"])) < 0.03:
            continue
        rows.append((key, float(t["t_d"]), float(f["t_d"]), float(t["t_s"]), float(f["t_s"]), float(t["u"]), float(f["u"])))
    with open(os.path.join(args.out, "compare.csv"), "w") as f:
        f.write("bone,coordinate,t_d_rendered,t_d_fitted,t_s_rendered,t_s_fitted,u_rendered,u_fitted\n")
        for (b, c), *v in rows:
            f.write(f"{b},{c}," + ",".join(f"{x:.4f}" for x in v) + "\n")
    if not rows:
        sys.exit("no coordinate moved enough to compare")
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.6))
    for ax, (i, j, name) in zip(axes, ((1, 2, "$t_d$"), (3, 4, "$t_s$"), (5, 6, "u [face units]"))):
        xs = [r[i] for r in rows]
        ys = [r[j] for r in rows]
        lo, hi = min(xs + ys), max(xs + ys)
        ax.plot([lo, hi], [lo, hi], color="0.6", lw=0.8)
        ax.plot(xs, ys, "o", ms=4)
        for r in rows:
            ax.annotate(f"{r[0][0]}.{r[0][1]}", (r[i], r[j]), fontsize=5, alpha=0.7)
        ax.set_xlabel(f"rendered {name}")
        ax.set_ylabel(f"recovered {name}")
        ax.grid(alpha=0.25)
    err = lambda i, j: sorted(abs(r[i] - r[j]) for r in rows)[len(rows) // 2]
    fig.suptitle(f"{args.emotion}: rendered ({args.res}px, {args.spp} spp) -> face-api 68 points -> facefarm fit;  "
                 f"median |Δt_d| {err(1, 2):.3f}, |Δt_s| {err(3, 4):.3f} over {len(rows)} coordinates", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    fig.savefig(os.path.join(args.out, "closed_loop.png"), dpi=110)
    print(f"{len(rows)} coordinates compared; median |dt_d| {err(1, 2):.4f}, |dt_s| {err(3, 4):.4f}, "
          f"|du| {err(5, 6):.4f} face units; wrote {args.out}/closed_loop.png")


if __name__ == "__main__":
    main()
