#!/usr/bin/env python3
"""facefarm against Blender's Cycles (CPU) on the same frame: the ICT head at level 2 as
`facefarm mesh` exports it, the ict.toml camera, one rect area light (the key), every
material diffuse 0.6, no environment, 4 path vertices (3 bounces), equal samples. Writes
the Blender Python script, runs `blender -b` and `facefarm render` one at a time,
twice each with different seeds; noise = RMS of the difference of the two renders / √2
relative to the mean (oiiotool --diff / --stats). Prints one JSON line for run_bench.py.

Usage: blender_compare.py BUILD_DIR SCRATCH_DIR [--quick] [--res N] [--spp N] [--reference] [--no-diffuse] [--no-skin]
(--reference: also records Cycles' mean in tests/bench/cycles_reference.toml, which the test
CyclesComparison.FacefarmMeanMatchesTheRecordedCyclesMean renders against without Blender.)
"""
import json, os, re, resource, subprocess, sys, time, tomllib

SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cycles_medium import cycles_subsurface_radius  # noqa: E402 (the Cycles side of the skin medium)
build, scratch = sys.argv[1], sys.argv[2]
quick = "--quick" in sys.argv
FF = os.path.join(build, "renderer", "facefarm")
ICT = os.path.join(SRC, "scenes", "ict.toml")
RES = 256 if quick else 512
SPP = 16 if quick else 64
if "--res" in sys.argv:
    RES = int(sys.argv[sys.argv.index("--res") + 1])
if "--spp" in sys.argv:
    SPP = int(sys.argv[sys.argv.index("--spp") + 1])
os.makedirs(scratch, exist_ok=True)
TIMES = {}  # CPU seconds of each run, by program


def read_sets(path):
    """The `--set` overrides of the comparison scene, one per line (# comments)."""
    return [l.strip() for l in open(path) if l.strip() and not l.lstrip().startswith("#")]


# The frame both renderers see: scenes/ict.toml's camera, the overrides' one key light.
SETS = read_sets(os.path.join(SRC, "tests", "bench", "cycles_compare.sets"))
_cam = tomllib.load(open(ICT, "rb"))["camera"]
CAMERA = dict(position=_cam["position"], look_at=_cam["look_at"], lens=_cam["focal_length"], sensor=_cam["sensor_width"])
_key = tomllib.loads(next(s for s in SETS if s.startswith("lights=")))["lights"]
assert len(_key) == 1 and _key[0]["width"] == _key[0]["height"], "the comparison has one square rect light"
KEY = dict(position=_key[0]["position"], look_at=_key[0]["look_at"], size=_key[0]["width"], intensity=_key[0]["intensity"])


def timed(cmd, **kw):
    """Runs cmd; (wall s, user+sys CPU s of the process, output). CPU time is the figure that
    holds on a loaded machine: the wall clock there measures the other jobs too."""
    t0, r0 = time.monotonic(), resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if p.returncode != 0:
        sys.exit(f"{cmd[0]} failed: {p.stderr[-1500:]}")
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    TIMES.setdefault(cmd[0], []).append(cpu)
    return time.monotonic() - t0, p.stdout + p.stderr


def stats(a, b):
    """(mean of a, RMS of a - b) over RGB, via oiiotool."""
    s = subprocess.run(["oiiotool", a, "--ch", "R,G,B", "--printstats"], capture_output=True, text=True).stdout
    mean = [float(x) for x in re.search(r"Stats Avg: ([\d.e+-]+) ([\d.e+-]+) ([\d.e+-]+)", s).groups()]
    d = subprocess.run(["oiiotool", a, "--ch", "R,G,B", b, "--ch", "R,G,B", "--diff"], capture_output=True, text=True).stdout
    rms = float(re.search(r"RMS error = ([\d.e+-]+)", d).group(1))
    return sum(mean) / 3, rms


# The skin of the second comparison: facefarm's default skin (albedo, mean free paths,
# roughness, IOR) on the skin and lips; in Cycles the Principled BSDF with random-walk
# subsurface of the same albedo and mean free paths (the radius Cycles turns into them,
# cycles_subsurface_radius) and a specular of the same IOR. The
# eyes, mouth and teeth stay grey diffuse (skin on a 1 mm cornea shell is no test).
SKIN = dict(albedo=[0.62, 0.43, 0.34], mean_free_path_mm=[1.2, 0.5, 0.25], roughness=0.45, ior=1.4)
SKIN_PARTS = ("skin", "lips")


# Cycles' radius for facefarm's medium, metres (Cycles 3.4 reads the radius as a diffusion
# length: facefarm's mean free paths as radii gave it 0.17 / 0.33 / 0.45 of them).
CYCLES_RADIUS_M = [r * 1e-3 for r in cycles_subsurface_radius(SKIN["albedo"], SKIN["mean_free_path_mm"], SKIN["ior"])]
SKIN_SETS = ["materials.bench_skin={type=\"skin\",albedo=%s,mean_free_path=%s,roughness=%g,ior=%g}"
             % (SKIN["albedo"], SKIN["mean_free_path_mm"], SKIN["roughness"], SKIN["ior"])]
SKIN_SETS += [f"parts.{p}=\"bench_skin\"" for p in SKIN_PARTS]


def scene_sets(material):
    """The --set arguments of one comparison: the diffuse scene, or it with skin on SKIN_PARTS."""
    lines = list(SETS)
    if material == "skin":
        lines = [l for l in lines if not any(l.startswith(f"parts.{p}=") for p in SKIN_PARTS)] + SKIN_SETS
    return [a for line in lines for a in ("--set", line)]


def facefarm_renders(material):
    """Two seeds of the comparison frame; [(wall s, render s)], [exr paths]."""
    sets = scene_sets(material)
    times, outs = [], []
    for seed in (1, 2):
        outdir = os.path.join(scratch, f"ff-{material}{seed}")
        cmd = [FF, "render", ICT, "--frames", "0", "--res", f"{RES}x{RES}", "--spp", str(SPP), "--threads", "2",
               "--out", outdir, "--overwrite", "--no-trajectories", "--set", f"render.seed={seed}"] + sets
        wall, log = timed(cmd)
        # The manifest's render seconds (the log rounds them and prints "2m47s" past a minute).
        manifest = json.load(open(os.path.join(outdir, "ict", "manifest.json")))
        times.append((wall, float(manifest["frames"]["0"]["render_seconds"])))
        outs.append(os.path.join(outdir, "ict", "frame.0000.exr"))
    return times, outs


# Blender: the exported limit surface, the same camera and light, Cycles on the CPU.
obj = os.path.join(scratch, "ict_l2.obj")
timed([FF, "mesh", ICT, "--frame", "0", "--level", "2", "--out", obj] + scene_sets("diffuse"))
script = os.path.join(scratch, "cycles_scene.py")
open(script, "w").write(f"""
import bpy, math, sys, time
from mathutils import Vector
args = sys.argv[sys.argv.index("--") + 1:]
seed, out, material = int(args[0]), args[1], args[2]
bpy.ops.wm.read_factory_settings(use_empty=True)
sc = bpy.context.scene
bpy.ops.wm.obj_import(filepath={obj!r}, forward_axis="Y", up_axis="Z")
def material_of(kind):
    mat = bpy.data.materials.new(kind); mat.use_nodes = True
    nt = mat.node_tree; nt.nodes.clear()
    if kind == "diffuse":
        bsdf = nt.nodes.new("ShaderNodeBsdfDiffuse"); bsdf.inputs["Color"].default_value = (0.6, 0.6, 0.6, 1)
    else:
        bsdf = nt.nodes.new("ShaderNodeBsdfPrincipled")
        bsdf.subsurface_method = "RANDOM_WALK"
        colour = (*{SKIN["albedo"]}, 1)
        bsdf.inputs["Base Color"].default_value = colour; bsdf.inputs["Subsurface Color"].default_value = colour
        bsdf.inputs["Subsurface"].default_value = 1.0  # a multiplier of the radius in 3.x
        bsdf.inputs["Subsurface Radius"].default_value = {CYCLES_RADIUS_M}  # metres: facefarm's mean free paths
        bsdf.inputs["Subsurface IOR"].default_value = {SKIN["ior"]}
        bsdf.inputs["Roughness"].default_value = {SKIN["roughness"]}
        bsdf.inputs["Specular"].default_value = (({SKIN["ior"]} - 1) / ({SKIN["ior"]} + 1)) ** 2 / 0.08  # F0 of the IOR
    o = nt.nodes.new("ShaderNodeOutputMaterial"); nt.links.new(bsdf.outputs[0], o.inputs["Surface"])
    return mat
grey, skin = material_of("diffuse"), material_of("skin")
# The OBJ's usemtl names are facefarm's surface parts: skin on the skin parts in the skin run.
for ob in sc.objects:
    if ob.type == "MESH":
        for slot in ob.material_slots:
            part = slot.material.name.split(".")[0] if slot.material else ""
            slot.material = skin if material == "skin" and part in {SKIN_PARTS!r} else grey
        if not ob.material_slots:
            ob.data.materials.append(grey)
def aim(ob, pos, target):
    ob.location = Vector(pos)
    ob.rotation_euler = (Vector(target) - Vector(pos)).to_track_quat("-Z", "Y").to_euler()
cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam")); sc.collection.objects.link(cam)
cam.data.lens = {CAMERA["lens"]}; cam.data.sensor_width = {CAMERA["sensor"]}; cam.data.sensor_fit = "HORIZONTAL"
aim(cam, {CAMERA["position"]}, {CAMERA["look_at"]}); sc.camera = cam
light = bpy.data.lights.new("key", "AREA"); light.shape = "SQUARE"; light.size = {KEY["size"]}
# Blender 3.x's Cycles gives an area light of power P the radiance P / (4 A) (4.0 changed
# the 4 to pi): with P = pi L A the image came out darker by exactly 4/pi, so P = 4 L A.
light.energy = {KEY["intensity"]} * 4 * {KEY["size"]} ** 2
lo = bpy.data.objects.new("key", light); sc.collection.objects.link(lo); aim(lo, {KEY["position"]}, {KEY["look_at"]})
world = bpy.data.worlds.new("w"); world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0; sc.world = world
sc.render.engine = "CYCLES"; sc.cycles.device = "CPU"; sc.cycles.samples = {SPP}
sc.cycles.use_adaptive_sampling = False; sc.cycles.use_denoising = False; sc.cycles.seed = seed
sc.cycles.max_bounces = 3; sc.cycles.diffuse_bounces = 3; sc.cycles.glossy_bounces = 3
sc.cycles.transmission_bounces = 3; sc.cycles.transparent_max_bounces = 0
sc.cycles.pixel_filter_type = "GAUSSIAN"; sc.cycles.filter_width = 1.5
sc.render.threads_mode = "FIXED"; sc.render.threads = 2
sc.render.resolution_x = {RES}; sc.render.resolution_y = {RES}; sc.render.resolution_percentage = 100
sc.view_settings.view_transform = "Standard"; sc.render.film_transparent = True
sc.render.image_settings.file_format = "OPEN_EXR"; sc.render.image_settings.color_depth = "32"
sc.render.filepath = out
t0 = time.time(); bpy.ops.render.render(write_still=True)
print("CYCLES_RENDER_SECONDS %.3f" % (time.time() - t0))
""")


def cycles_renders(material):
    times, outs = [], []
    for seed in (1, 2):
        out = os.path.join(scratch, f"cycles-{material}{seed}.exr")
        wall, log = timed(["blender", "-b", "--python", script, "--", str(seed), out, material])
        times.append((wall, float(re.search(r"CYCLES_RENDER_SECONDS ([\d.]+)", log).group(1))))
        outs.append(out)
    return times, outs


def compare(material):
    """Times, noise (RMS of two seeds / √2 over the mean) and means of both renderers."""
    ff_times, ff_out = facefarm_renders(material)
    ff_cpu = min(TIMES[FF][-2:])
    cy_times, cy_out = cycles_renders(material)
    cy_cpu = min(TIMES["blender"][-2:])
    ff_mean, ff_rms = stats(ff_out[0], ff_out[1])
    cy_mean, cy_rms = stats(cy_out[0], cy_out[1])
    if material == "diffuse" and "--reference" in sys.argv:
        version = subprocess.run(["blender", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
        cy_mean2 = stats(cy_out[1], cy_out[0])[0]
        open(os.path.join(SRC, "tests", "bench", "cycles_reference.toml"), "w").write(
            f"# Written by tests/bench/blender_compare.py --reference: the mean (RGB, linear) of\n"
            f"# {version} Cycles' render of scenes/ict.toml + cycles_compare.sets, two seeds averaged.\n"
            f"resolution = {RES}\nspp = {SPP}\nmean = {0.5 * (cy_mean + cy_mean2):.6f}\n"
            f"measured = \"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}\"\n")
    r = dict(ff_noise=ff_rms / 2 ** 0.5 / ff_mean, cy_noise=cy_rms / 2 ** 0.5 / cy_mean, ff_mean=ff_mean, cy_mean=cy_mean,
             ff_r=min(t[1] for t in ff_times), cy_r=min(t[1] for t in cy_times),
             ff_w=min(t[0] for t in ff_times), cy_w=min(t[0] for t in cy_times))
    # Noise falls as 1/sqrt(time): the time each needs for equal noise scales as noise².
    r["speed_render"] = (r["cy_r"] * r["cy_noise"] ** 2) / (r["ff_r"] * r["ff_noise"] ** 2)
    r["speed_process"] = (r["cy_w"] * r["cy_noise"] ** 2) / (r["ff_w"] * r["ff_noise"] ** 2)
    r["ff_cpu"], r["cy_cpu"] = ff_cpu, cy_cpu
    r["speed_cpu"] = (cy_cpu * r["cy_noise"] ** 2) / (ff_cpu * r["ff_noise"] ** 2)
    return r


def describe(r):
    return (f"facefarm render {r['ff_r']:.1f} s (process {r['ff_w']:.1f} s), noise {100 * r['ff_noise']:.2f} %; "
            f"Cycles render {r['cy_r']:.1f} s (process {r['cy_w']:.1f} s), noise {100 * r['cy_noise']:.2f} %; "
            f"means {r['ff_mean']:.4f} vs {r['cy_mean']:.4f}; facefarm faster at equal noise {r['speed_render']:.2f}× "
            f"by render time, {r['speed_process']:.2f}× by whole process, {r['speed_cpu']:.2f}× by process CPU time "
            f"({r['ff_cpu']:.1f} s vs {r['cy_cpu']:.1f} s)")


diffuse = None if "--no-diffuse" in sys.argv else compare("diffuse")
skin = None if "--no-skin" in sys.argv else compare("skin")
figure = f"{RES}×{RES}, {SPP} spp: diffuse: {describe(diffuse) if diffuse else 'not measured'}; skin (facefarm skin vs Cycles random-walk Principled): " + (
    describe(skin) if skin else "not measured")
met = bool(diffuse) and diffuse["speed_render"] >= 2 and diffuse["speed_process"] >= 2 and bool(skin) and skin["speed_render"] >= 2
print(json.dumps(dict(figure=figure, met=met, diffuse=diffuse, skin=skin)))
