#!/usr/bin/env python3
"""Runs facefarm's benchmark programs and writes docs/benchmarks.md: the seven rows of
issue 13, each with its figure, target, verdict, and the date, machine and load under
which it was measured. Called by scripts/bench (which builds first); every figure comes
from a program or command run here, so rerunning scripts/bench reproduces the table.

Usage: run_bench.py BUILD_DIR OUT.md [--quick] [--rows 1,2,...] [--blender-result FILE]
(--blender-result: row 6 from the JSON line an earlier blender_compare.py run printed.)
"""
import datetime, json, os, platform, re, shutil, statistics as st, subprocess, sys, tempfile, time

SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
build, out_md = sys.argv[1], sys.argv[2]
quick = "--quick" in sys.argv
rows_wanted = None
if "--rows" in sys.argv:
    rows_wanted = {int(x) for x in sys.argv[sys.argv.index("--rows") + 1].split(",")}
FF = os.path.join(build, "renderer", "facefarm")
TESTS = os.path.join(build, "tests")
REPEAT = 3 if quick else 5
scratch = tempfile.mkdtemp(prefix="facefarm_bench_")
cache = os.path.join(scratch, "cache")
ENV = dict(os.environ, FACEFARM_CACHE=cache)


def run(cmd, env=ENV, timeout=3600):
    """Runs cmd; returns (wall s, user+sys CPU s, peak RSS MiB, stdout)."""
    t0 = time.monotonic()
    p = subprocess.Popen(["/usr/bin/time", "-f", "@@%U %S %M", *cmd], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env)
    out, err = p.communicate(timeout=timeout)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}): {err[-2000:]}")
    m = re.findall(r"@@([\d.]+) ([\d.]+) (\d+)", err)[-1]
    return wall, float(m[0]) + float(m[1]), int(m[2]) / 1024.0, out + err  # the summary line is on stderr


def median_runs(cmd, n=REPEAT, env=ENV):
    rs = [run(cmd, env) for _ in range(n)]
    return st.median(r[0] for r in rs), st.median(r[1] for r in rs), max(r[2] for r in rs), rs[-1][3]


def gbench(binary, flt, min_time=0.3, reps=REPEAT):
    """Google Benchmark runs of one filter, alternated reps times; {run_name: [results]}."""
    res = {}
    for _ in range(reps):
        p = subprocess.run([os.path.join(TESTS, binary), f"--benchmark_filter={flt}",
                            f"--benchmark_min_time={min_time}", "--benchmark_format=json"],
                           capture_output=True, text=True, env=ENV, check=True)
        for b in json.loads(p.stdout)["benchmarks"]:
            res.setdefault(b["run_name"].replace("/real_time", ""), []).append(b)
    return res


def med(res, name, field):
    return st.median(x[field] for x in res[name])


def render(scene, frames, extra, env=ENV):
    outdir = os.path.join(scratch, "out")
    cmd = [FF, "render", scene, "--frames", frames, "--out", outdir, "--overwrite", "--no-trajectories",
           "--set", "output.preview=false", *extra]
    return run(cmd, env)


def render_seconds(stdout):
    m = re.search(r"rendered, ([\d.]+)s in total", stdout)
    return float(m.group(1)) if m else float("nan")


rows = {}
load_before = os.getloadavg()
DEFAULT = os.path.join(SRC, "scenes", "default.toml")
ICT = os.path.join(SRC, "scenes", "ict.toml")
have_ict = os.path.exists(os.path.join(SRC, "..", "shared", "assets", "ict-facekit", "generic_neutral_mesh.obj"))


def write_table():
    """Writes out_md with the rows measured so far (merged with the file's other rows)."""
    load_after = os.getloadavg()
    cpu_model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine())
    machine = f"{platform.node()}, {os.cpu_count()} cores, {cpu_model}"

    # Merge with the rows already in the file (a --rows run updates only those).
    old = {}
    if os.path.exists(out_md):
        for line in open(out_md):
            m = re.match(r"\| (\d) \| (.*) \|$", line.rstrip("\n"))
            if m:
                old[int(m.group(1))] = line.rstrip("\n")
    lines = ["# facefarm benchmarks", "",
             "Written by `scripts/bench` (tests/bench/run_bench.py); rerun it to reproduce. Each row: the figure, the",
             "target of issue 13, whether it is met, what measured it, and when, with the 1-minute load average at the",
             "time (the machine has 2 cores shared with other work: a load well above 2 means the wall-clock figures",
             "are pessimistic and the thread scaling is limited by the machine, not the code).", "",
             "Why row 3 falls short, measured part by part: [tracer_throughput.md](tracer_throughput.md).", "",
             f"Machine: {machine}. " + ("Quick mode (fewer repetitions)." if quick else "Medians of 5 runs."), "",
             "| # | what | figure | target | met | measured by | when (load) |", "|---|---|---|---|---|---|---|"]
    for n in range(1, 8):
        if n in rows:
            r = rows[n]
            met = {True: "yes", False: "**no**", None: "—"}[r["met"]]
            lines.append(f"| {n} | {r['what']} | {r['figure']} | {r['target']} | {met} | {r['how']} | {r['when']} ({r['load']}) |")
        elif n in old:
            lines.append(old[n])
        else:
            lines.append(f"| {n} | not measured yet | | | | | |")
    open(out_md, "w").write("\n".join(lines) + "\n")
    return lines


def row(n, what, figure, target, met, how):
    rows[n] = dict(what=what, figure=figure, target=target, met=met, how=how,
                   when=datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M UTC"), load="%.1f" % os.getloadavg()[0])
    write_table()  # each row as soon as it is measured: a later failure keeps it


def want(n):
    return rows_wanted is None or n in rows_wanted


# 1. Per-frame geometry update vs the frame's render time at the demo's quality.
if want(1):
    fb = gbench("face_bench", "Level2", 0.5)
    sg = gbench("trace_bench", "BM_SetGeometry/1/0", 0.3)
    geo_builtin = med(fb, "BM_BuiltinHeadFrameLevel2", "real_time") + med(sg, "BM_SetGeometry/1/0", "real_time")
    parts = [f"built-in {geo_builtin:.1f} ms (skin+subdiv+normals {med(fb, 'BM_BuiltinHeadFrameLevel2', 'real_time'):.1f}, refit {med(sg, 'BM_SetGeometry/1/0', 'real_time'):.1f})"]
    # The demo frame (default scene: 400x500, 64 spp) rendered at a quarter of its pixels,
    # scaled by 4: the cost per pixel-sample is flat (row 7).
    w, c, _, o = render(DEFAULT, "24", ["--res", "200x250"])
    demo_builtin = render_seconds(o) * 4 * 1000
    ratios = [geo_builtin / demo_builtin]
    parts.append(f"demo frame {demo_builtin / 1000:.1f} s → {100 * ratios[0]:.2f} %")
    if have_ict and "BM_IctHeadFrameLevel2" in fb:
        geo_ict = med(fb, "BM_IctHeadFrameLevel2", "real_time") * (1 + med(sg, "BM_SetGeometry/1/0", "real_time") / med(fb, "BM_BuiltinHeadFrameLevel2", "real_time"))
        w, c, _, o = render(ICT, "24", ["--res", "160x160"])
        demo_ict = render_seconds(o) * 4 * 1000  # scenes/ict.toml is 320x320, 16 spp
        ratios.append(geo_ict / demo_ict)
        parts.append(f"ICT {med(fb, 'BM_IctHeadFrameLevel2', 'real_time'):.1f} ms + refit (scaled) vs {demo_ict / 1000:.1f} s → {100 * ratios[1]:.2f} %")
    row(1, "per-frame geometry update (pose, skinning, subdivision, normals, Embree refit) at level 2 / render time of the demo frame",
        "; ".join(parts), "< 2 %", all(r < 0.02 for r in ratios),
        "tests/bench/face_bench, trace_bench BM_SetGeometry/1/0 (refit); render of the scene's frame 24 at 1/4 of its pixels × 4")

# 2. Setup before the first sample, cold (empty rig cache) and warm.
if want(2):
    def setup(scene, cache_dir):
        env = dict(ENV, FACEFARM_CACHE=cache_dir)
        walls, cpus = [], []
        for _ in range(REPEAT):
            p = subprocess.run([os.path.join(TESTS, "setup_bench"), scene], capture_output=True, text=True, env=env, check=True)
            j = json.loads(p.stdout)
            walls.append(j["setup"][0]), cpus.append(j["setup"][1])
        return st.median(walls), st.median(cpus), j
    load_w, load_c, _, _ = median_runs([FF, "--version"])
    figs, met = [f"`facefarm --version` {load_w:.2f} s wall, {load_c:.2f} s CPU (dynamic loading)"], True
    for name, scene, target in [("built-in", DEFAULT, 0.5), ("ICT", ICT, 1.0)]:
        if name == "ICT" and not have_ict:
            figs.append("ICT: asset absent")
            met = False
            continue
        cold_w, cold_c, _ = setup(scene, "off")
        warm_dir = os.path.join(scratch, "cache-" + name)
        subprocess.run([os.path.join(TESTS, "setup_bench"), scene], capture_output=True, env=dict(ENV, FACEFARM_CACHE=warm_dir), check=True)
        warm_w, warm_c, j = setup(scene, warm_dir)
        # The whole process of a 64-sample frame: setup, 8×8 pixels × 1 spp, the EXR written.
        tiny_w, tiny_c, _, _ = median_runs([FF, "render", scene, "--frames", "24", "--res", "8x8", "--spp", "1",
                                            "--out", os.path.join(scratch, "tiny"), "--overwrite", "--no-trajectories",
                                            "--set", "output.preview=false"], env=dict(ENV, FACEFARM_CACHE=warm_dir))
        met = met and tiny_w < target
        phases = ", ".join(f"{k} {j[k][1]:.2f}" for k in ["pipeline", "first_geometry", "renderer_bvh"])
        figs.append(f"{name}: whole process of an 8×8 1-spp frame {tiny_w:.2f} s wall, {tiny_c:.2f} s CPU; "
                    f"in-process setup {warm_w:.2f} s wall / {warm_c:.2f} s CPU ({phases} CPU s); "
                    f"without the rig cache {cold_w:.2f} s wall")
    row(2, "process setup before the first sample (libraries, scene, head, rig weights, subdivision tables, BVH), rig cache warm",
        "; ".join(figs), "< 0.5 s built-in, < 1 s ICT (wall)", met,
        "`facefarm render --res 8x8 --spp 1` whole process (median) + tests/bench/setup_bench (phases) + `facefarm --version`; cold = FACEFARM_CACHE=off")

# 3 and 4. Ray throughput vs pure Embree; thread scaling.
if want(3) or want(4):
    tb = gbench("trace_bench", "BM_PathTracer|BM_EmbreeIncoherentRays|BM_EmbreePacket|BM_EmbreeTracerRays|BM_SceneTracerRays|BM_ParallelControl", 0.3)
    if want(3):
        lim = {k: med(tb, f"{k}/2", "rays_per_second") for k in
               ["BM_EmbreeIncoherentRays", "BM_EmbreePacket4", "BM_EmbreePacket8", "BM_EmbreePacket16"]}
        best = max(lim, key=lim.get)
        tr = med(tb, "BM_PathTracer/2", "rays_per_second")
        # The fairness check: the tracer's own recorded rays (camera, bounce, walk, shadow)
        # through bare Embree; random rays from a box around the head mostly miss it.
        own = med(tb, "BM_EmbreeTracerRays/2", "rays_per_second")
        hit_random = med(tb, "BM_EmbreeIncoherentRays/2", "hit_fraction")
        occl = med(tb, "BM_EmbreeTracerRays/2", "occlusion_fraction")
        # The same rays through EmbreeScene (filter, tie-break, hit resolution; no shading):
        # the tracer's time per ray over bare Embree split into that query layer and shading.
        api = med(tb, "BM_SceneTracerRays/2", "rays_per_second")
        gap_ns = 1e9 / tr - 1e9 / own
        query_share = (1e9 / api - 1e9 / own) / gap_ns
        row(3, "path tracer rays/s on the default head scene / best pure-Embree incoherent rays (rtcIntersect1, 4/8/16 packets), 2 threads",
            f"{tr / 1e6:.2f} M / {lim[best] / 1e6:.2f} M ({best.replace('BM_Embree', '')}) = {tr / lim[best]:.2f}; "
            + ", ".join(f"{k.replace('BM_Embree', '')} {v / 1e6:.2f} M" for k, v in lim.items())
            + f" (random rays, {100 * hit_random:.0f} % hit the head); the tracer's own rays through bare Embree "
            f"{own / 1e6:.2f} M ({100 * occl:.0f} % shadow rays) → tracer / its own rays {tr / own:.2f}; "
            f"those rays through facefarm's query API (nearest-hit filter, tie-break, hit resolution, no shading) {api / 1e6:.2f} M: "
            f"of the tracer's {gap_ns:.0f} ns per ray over bare Embree, {100 * query_share:.0f} % is the query layer, "
            f"{100 * (1 - query_share):.0f} % shading and sampling",
            "≥ 0.70", tr / lim[best] >= 0.70,
            "tests/bench/trace_bench (BM_PathTracer counts every ray it traces: camera, bounce, skin-walk segments, "
            "shadow rays; BM_EmbreeTracerRays replays exactly those queries with no filter, hit resolution or shading; "
            "BM_SceneTracerRays replays them through EmbreeScene)")
    if want(4):
        s_render = med(tb, "BM_PathTracer/2", "rays_per_second") / med(tb, "BM_PathTracer/1", "rays_per_second")
        s_ctrl = med(tb, "BM_ParallelControl/1", "real_time") / med(tb, "BM_ParallelControl/2", "real_time")
        w1 = median_runs([FF, "render", DEFAULT, "--frames", "24", "--res", "100x125", "--spp", "256", "--threads", "1",
                          "--out", os.path.join(scratch, "o1"), "--overwrite", "--no-trajectories"])[0]
        w2 = median_runs([FF, "render", DEFAULT, "--frames", "24", "--res", "100x125", "--spp", "256", "--threads", "2",
                          "--out", os.path.join(scratch, "o2"), "--overwrite", "--no-trajectories"])[0]
        row(4, "thread scaling 1 → 2 threads", f"render {s_render:.2f}× (integer-loop control {s_ctrl:.2f}×); whole process {w1 / w2:.2f}× ({w1:.1f} s → {w2:.1f} s)",
            "≥ 1.85× render", s_render >= 1.85, "trace_bench BM_PathTracer/1 vs /2; `facefarm render` default frame 24, 100×125, 256 spp")

# 5. Peak memory.
if want(5):
    _, _, rss_hd, _ = render(DEFAULT, "24", ["--res", "1920x1080", "--spp", "1",
                                              "--set", 'render.aovs=["albedo","N","Z","P","material","samples","variance"]'])
    figs, met = [f"1920×1080 all AOVs {rss_hd:.0f} MiB"], rss_hd <= 1536
    if have_ict:
        _, _, rss_l3, _ = render(ICT, "24", ["--res", "64x64", "--spp", "1", "--set", "face.subdivision_level=3"])
        figs.append(f"ICT level 3 {rss_l3:.0f} MiB")
        met = met and rss_l3 <= 1536
    row(5, "peak memory (max RSS of the process)", "; ".join(figs), "≤ 1.5 GiB", met, "/usr/bin/time %M of `facefarm render`")

# 7. Batch throughput and cost per pixel-sample.
def manifest_render_seconds(outdir):
    """Sum of the frames' render() seconds (FrameRenderer only) in the shot manifests."""
    total = 0.0
    for root, _, files in os.walk(outdir):
        if "manifest.json" in files:
            for f in json.load(open(os.path.join(root, "manifest.json")))["frames"].values():
                total += f.get("render_seconds", 0.0)
    return total


if want(7):
    # The demo batch (scripts/demo: 224×280, 16 spp, 12 fps, all frames); --quick: the
    # first 4 frames of each emotion.
    batch_out = os.path.join(scratch, "batch")
    args = [FF, "batch", DEFAULT, "--res", "224x280", "--spp", "16", "--set", "animation.fps=12",
            "--out", batch_out, "--overwrite", "--no-finish"] + (["--frames", "0-3"] if quick else [])
    t0 = time.monotonic()
    p = subprocess.run(args, capture_output=True, text=True, env=ENV)
    bwall = time.monotonic() - t0
    if p.returncode != 0:
        raise RuntimeError("facefarm batch failed: " + p.stderr[-2000:])
    nframes = sum(1 for _, _, fs in os.walk(batch_out) for f in fs if f.endswith(".exr") and not f.startswith("."))
    fph = 3600 * nframes / bwall
    brender = manifest_render_seconds(batch_out)
    # Cost per pixel-sample: the render phase (FrameRenderer::render, from the manifests)
    # and the whole process, over frame count and resolution.
    cps = []
    # Medians of REPEAT runs per cell, the cells interleaved: one run of a 0.4 s frame moves by
    # 10-20 % on this machine, more than the flatness being measured.
    cells = [("60x60", "24", 1), ("120x120", "24", 1), ("120x120", "20-27", 8), ("240x240", "24", 1)]
    samples = {cell: ([], []) for cell in cells}
    for _ in range(REPEAT):
        for res, fr, n in cells:
            out = os.path.join(scratch, "cps-" + res + "-" + str(n))
            w, c, _, o = run([FF, "render", DEFAULT, "--frames", fr, "--res", res, "--spp", "32", "--out", out,
                              "--overwrite", "--no-trajectories", "--set", "output.preview=false"])
            wpx, hpx = map(int, res.split("x"))
            ps = wpx * hpx * 32 * n
            samples[(res, fr, n)][0].append(1e9 * manifest_render_seconds(out) / ps)
            samples[(res, fr, n)][1].append(1e9 * w / ps)
    for res, fr, n in cells:
        render_ns, whole_ns = samples[(res, fr, n)]
        cps.append((res, n, st.median(render_ns), st.median(whole_ns)))
    flat = max(x[2] for x in cps) / min(x[2] for x in cps)
    row(7, "whole-batch throughput of the six-emotion demo batch (scripts/demo: 224×280, 16 spp, 12 fps), and ns per pixel-sample (default scene, 32 spp)",
        f"{fph:.0f} frames/h ({nframes} frames in {bwall:.0f} s wall, of which render {brender:.0f} s{'; first 4 frames of each emotion' if quick else ''}); "
        "ns/pixel-sample render phase (whole process): "
        + ", ".join(f"{r} {n} frame(s) {v:.0f} ({wv:.0f})" for r, n, v, wv in cps)
        + f"; render-phase max/min {flat:.2f}",
        "flat cost per pixel-sample (render phase max/min ≤ 1.15)", flat <= 1.15,
        "`facefarm batch scenes/default.toml --no-finish` (wall); `facefarm render` at 4 sizes, render seconds from the manifests, median of the repetitions")

# 6. Blender 3.4 Cycles side by side.
if want(6):
    blender = shutil.which("blender")
    if not blender or not have_ict:
        row(6, "facefarm vs Blender Cycles, ICT head level 2", "not measured: " + ("blender not installed" if not blender else "ICT asset absent"),
            "≥ 2× faster at equal noise", None, "tests/bench/blender_compare.py")
    else:
        if "--blender-result" in sys.argv:  # the JSON line of an earlier blender_compare.py run
            p = subprocess.CompletedProcess([], 0, open(sys.argv[sys.argv.index("--blender-result") + 1]).read(), "")
        else:
            p = subprocess.run([sys.executable, os.path.join(SRC, "tests", "bench", "blender_compare.py"), build, scratch]
                               + (["--quick"] if quick else []), capture_output=True, text=True, env=ENV)
        if p.returncode != 0:
            row(6, "facefarm vs Blender Cycles", "failed: " + p.stderr.strip().splitlines()[-1][:200], "≥ 2×", None, "tests/bench/blender_compare.py")
        else:
            j = json.loads(p.stdout.strip().splitlines()[-1])
            row(6, "facefarm vs Blender 3.4 Cycles: ICT head level 2, one area light, equal samples (size and spp in the figure; 512×512, 64 spp without --quick): every part diffuse 0.6; then facefarm's skin on the skin vs Cycles' Principled random-walk subsurface (same albedo, IOR and per-channel mean free path: Cycles' radius is converted, see blender_compare.py)",
                j["figure"], "≥ 2× faster at equal noise (render and whole process); skin SSS vs random walk ≥ 2×",
                j["met"], "tests/bench/blender_compare.py (writes and runs the Blender script; the facefarm side is scenes/ict.toml + tests/bench/cycles_compare.sets, whose diffuse mean the test CyclesComparison checks against Cycles' without Blender)")

lines = write_table()
shutil.rmtree(scratch, ignore_errors=True)
print("\n".join(lines))
