#!/usr/bin/env python3
"""scripts/face-api/attribute on a small render of the built-in joy apex: greying out the
mouth must take most of P(happy) away (the smile is what the net reads) while greying out
the brows must not; its own forward pass must agree with the detector's P; the ascent must
raise P(sad); the overlays must be written. A missing file: exit 2, one line naming it,
nothing written. Exit 77 (skipped) when Node/npm or the classifier's packages are missing.
Usage: attribute_test.py FACEFARM SCRIPTS_DIR SCENES_DIR"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

facefarm, scripts_dir, scenes_dir = sys.argv[1:4]
attribute = os.path.join(scripts_dir, "face-api", "attribute")
failures = []

if not shutil.which("node") or subprocess.run([os.path.join(scripts_dir, "face-api", "install")],
                                               capture_output=True).returncode != 0:
    print("skipped: node or the face-api packages are not available")
    sys.exit(77)

with tempfile.TemporaryDirectory() as tmp:
    # Bad input first: a missing image is a located input error, and nothing is written.
    out_bad = os.path.join(tmp, "bad")
    missing = os.path.join(tmp, "no_such.png")
    run = subprocess.run([attribute, missing, "--class", "happy", "--out", out_bad], capture_output=True, text=True)
    lines = [l for l in run.stderr.splitlines() if l.strip()]
    if run.returncode != 2:
        failures.append(f"missing file: exit {run.returncode}, expected 2")
    if len(lines) != 1 or missing not in lines[0]:
        failures.append(f"missing file: expected one line naming {missing}, got {lines}")
    if os.path.exists(out_bad):
        failures.append("missing file: the output folder was created")
    run = subprocess.run([attribute, missing, "--class", "smug"], capture_output=True, text=True)
    if run.returncode != 2 or "--class" not in run.stderr:
        failures.append(f"unknown class: exit {run.returncode}, stderr {run.stderr.strip()[:200]}")

    # The built-in joy apex, front view, small: enough for the net (P(happy) ~1). 16 spp, not 4:
    # at 4 spp the face detector's own grain decides (seed 1 read sad .72 after the eye-corner
    # change, happy .85 before; seeds 2/3 happy .94-.98 either way; at 16 spp happy .99-1.00).
    render = subprocess.run([facefarm, "render", os.path.join(scenes_dir, "emotions", "joy.toml"), "--frames", "24",
                             "--res", "160x200", "--spp", "16", "--no-trajectories", "--overwrite", "--out", tmp,
                             "--set", "output.shot=joy", "--set", "camera.position=[0,-0.72,-0.015]"],
                            capture_output=True, text=True)
    if render.returncode != 0:
        print("render failed:", render.stderr)
        sys.exit(1)
    frame = os.path.join(tmp, "joy", "frame.0024.png")
    out = os.path.join(tmp, "att")
    run = subprocess.run([attribute, frame, "--class", "happy", "--out", out, "--samples", "4", "--stride", "8",
                          "--steps", "10"], capture_output=True, text=True)
    if run.returncode != 0:
        print("attribute failed:", run.stderr)
        sys.exit(1)
    r = json.loads(run.stdout)
    mouth = r["regions"]["mouth"]["occlusion_drop"]
    brows = r["regions"]["brows"]["occlusion_drop"]
    print(f"P(happy) wasm {r['p_wasm']} cpu {r['p_cpu']} detect {r['detect_p']}; occlusion drop mouth {mouth} "
          f"brows {brows}; ascent {r['ascent']}")
    if r["p_wasm"] < 0.5:
        failures.append(f"the joy apex reads P(happy) {r['p_wasm']}, expected > 0.5 (the render changed?)")
    if abs(r["p_wasm"] - r["detect_p"]) > 0.01 or abs(r["p_cpu"] - r["p_wasm"]) > 0.02:
        failures.append("the tool's forward pass does not reproduce the detector's P(happy)")
    if mouth < 0.5:
        failures.append(f"greying the mouth drops P(happy) by {mouth}, expected > 0.5")
    if brows > 0.1:
        failures.append(f"greying the brows drops P(happy) by {brows}, expected < 0.1")
    # The sliding patch agrees: inside the mouth box it takes more of P(happy) than on the brows.
    patch_mouth = r["regions"]["mouth"]["patch_drop_mean"]
    patch_brows = r["regions"]["brows"]["patch_drop_mean"]
    print(f"occlusion map mean drop: mouth {patch_mouth}, brows {patch_brows}")
    if patch_mouth < 0.05 or patch_mouth < patch_brows + 0.05:
        failures.append(f"the occlusion map's mouth drop {patch_mouth} is not above the brows' {patch_brows} + 0.05")
    # The ascent on another class must move its probability up from the start.
    run = subprocess.run([attribute, frame, "--class", "sad", "--samples", "2", "--stride", "16", "--steps", "10"],
                         capture_output=True, text=True)
    s = json.loads(run.stdout) if run.returncode == 0 else None
    if not s or s["ascent"]["p_after"] <= s["p_cpu"]:
        failures.append(f"ascent on sad did not raise P(sad): {run.stdout.strip()[:300]} {run.stderr.strip()[:200]}")
    for f in r.get("written", []):
        if not os.path.getsize(f):
            failures.append(f"{f} not written")
    if len(r.get("written", [])) != 5:
        failures.append(f"expected 5 overlays, got {r.get('written')}")

for f in failures:
    print("FAIL", f)
sys.exit(1 if failures else 0)
