#!/usr/bin/python3
"""RMSE of the default head against a high-spp reference, as spp grows, for one or more
facefarm binaries (e.g. before and after a sampler change). Renders frame 0 of
scenes/default.toml at a small resolution, measures the RGB RMSE with `oiiotool --diff`
and plots log-log curves with a 1/sqrt(spp) guide.

  scripts/rmse_vs_spp.py --binary after=build/renderer/facefarm \
      --binary before=/tmp/old/build/renderer/facefarm --out docs/renderer/rmse_vs_spp.png

The reference uses another seed than the measured renders, so its noise is independent
of theirs (the measured RMSE includes the reference's own noise, sqrt(spp/ref_spp) of it).
"""
import argparse
import pathlib
import re
import subprocess
import tempfile

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def render(binary, scene, out, spp, res, seed):
    subprocess.run(["nice", "-n", "10", binary, "render", scene, "--frames", "0", "--res", res,
                    "--spp", str(spp), "--out", str(out), "--no-trajectories", "--overwrite",
                    "--set", f"render.seed={seed}"], check=True, stdout=subprocess.DEVNULL)
    return next(pathlib.Path(out).rglob("*.0000.exr"))


def rmse(a, b):
    text = subprocess.run(["oiiotool", str(a), "--ch", "R,G,B", str(b), "--ch", "R,G,B", "--diff"],
                          capture_output=True, text=True).stdout
    return float(re.search(r"RMS error = ([0-9.eE+-]+)", text).group(1))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--binary", action="append", required=True, help="label=path (repeatable)")
    p.add_argument("--reference-binary", help="binary for the reference (default: the first)")
    p.add_argument("--scene", default="scenes/default.toml")
    p.add_argument("--res", default="100x125")
    p.add_argument("--spp", default="4,16,64,256")
    p.add_argument("--reference-spp", type=int, default=2048)
    p.add_argument("--reference-exr", help="an existing reference render (skips rendering it)")
    p.add_argument("--out", default="docs/renderer/rmse_vs_spp.png")
    args = p.parse_args()
    binaries = [b.split("=", 1) for b in args.binary]
    spps = [int(s) for s in args.spp.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        ref = args.reference_exr or render(args.reference_binary or binaries[0][1], args.scene, tmp / "ref",
                                           args.reference_spp, args.res, 987654321)
        curves = {}
        for label, binary in binaries:
            curves[label] = [rmse(render(binary, args.scene, tmp / f"{label}_{s}", s, args.res, 1), ref) for s in spps]
            print(label, " ".join(f"{s} spp: {e:.5g}" for s, e in zip(spps, curves[label])))
    fig, ax = plt.subplots(figsize=(4.2, 3.2), dpi=110)
    for label, errors in curves.items():
        ax.loglog(spps, errors, "o-", label=label)
    first = next(iter(curves.values()))
    ax.loglog(spps, [first[0] * (spps[0] / s) ** 0.5 for s in spps], "k:", lw=1, label="∝ 1/√spp")
    ax.set_xlabel("samples per pixel")
    ax.set_ylabel("RGB RMSE vs reference")
    ax.set_title(f"default head {args.res}, reference {args.reference_spp} spp", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    pathlib.Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out)


if __name__ == "__main__":
    main()
