#!/usr/bin/env python3
"""Silhouettes of heads overlaid, aligned at the eyes (issue 11): the mid-sagittal
profile, the front outline and horizontal sections at brow, eye, nose, mouth, chin and
neck heights, drawn from `facefarm mesh` OBJ files (metres, face frame: +X subject's
left, -Y out of the face, +Z up).

Each head is moved so the midpoint of its eyeball centres (the mean of each eye's
sclera/iris/pupil vertices) is the origin and scaled so its inter-pupillary distance is
63 mm, the built-in head's. Only the skin (and lips) faces are cut.

Usage: head_silhouettes.py OUT.png LABEL=FILE.obj[:RRGGBB] ...   (first drawn first)
Needs oiiotool (OpenImageIO) to write the PNG and its labels.
"""
import math
import os
import subprocess
import sys
import tempfile

SKIN = {"skin", "lips"}
EYE = {"sclera", "iris", "pupil"}


def read_obj(path):
    """Vertices, skin triangles (index triples) and eye vertex indices."""
    verts, tris, eye = [], [], set()
    obj, mtl = "", ""
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                _, x, y, z = line.split()[:4]
                verts.append((float(x), float(y), float(z)))
            elif line.startswith("f "):
                idx = [int(t.split("/")[0]) - 1 for t in line.split()[1:]]
                if obj == "skin" and mtl in SKIN:
                    for k in range(1, len(idx) - 1):
                        tris.append((idx[0], idx[k], idx[k + 1]))
                elif obj.startswith("eye") and (mtl in EYE or obj != "eyes"):
                    eye.update(idx)
            elif line.startswith("o "):
                obj = line.split()[1]
            elif line.startswith("usemtl "):
                mtl = line.split()[1]
    return verts, tris, eye


def aligned(path):
    verts, tris, eye = read_obj(path)
    sides = [[verts[i] for i in eye if verts[i][0] > 0], [verts[i] for i in eye if verts[i][0] < 0]]
    centres = [tuple(sum(p[k] for p in s) / len(s) for k in range(3)) for s in sides]
    mid = tuple(0.5 * (centres[0][k] + centres[1][k]) for k in range(3))
    scale = 0.063 / math.dist(centres[0], centres[1])
    moved = [tuple((p[k] - mid[k]) * scale for k in range(3)) for p in verts]
    return moved, tris


def section(verts, tris, axis, c):
    """Segments of the plane coord(axis) = c, in the other two coordinates (in order)."""
    a, b = [k for k in range(3) if k != axis]
    out = []
    for t in tris:
        d = [verts[i][axis] - c for i in t]
        pts = []
        for e in range(3):
            p, q = verts[t[e]], verts[t[(e + 1) % 3]]
            dp, dq = d[e], d[(e + 1) % 3]
            if (dp < 0) != (dq < 0):
                s = dp / (dp - dq)
                pts.append((p[a] + s * (q[a] - p[a]), p[b] + s * (q[b] - p[b])))
        if len(pts) == 2:
            out.append(pts)
    return out


def front_outline(verts, tris, z_lo=-0.18, z_hi=0.14, step=0.001):
    """The front view's outline: the largest |x| of the skin per 1 mm of height."""
    used = {i for t in tris for i in t}
    best = {}
    for i in used:
        x, _, z = verts[i]
        if z_lo <= z <= z_hi:
            k = int((z - z_lo) / step)
            best[k] = max(best.get(k, 0.0), abs(x))
    ks = sorted(best)
    right = [(best[k], z_lo + (k + 0.5) * step) for k in ks]
    left = [(-x, z) for x, z in right]
    return [[right[i], right[i + 1]] for i in range(len(right) - 1)] + \
           [[left[i], left[i + 1]] for i in range(len(left) - 1)]


class Canvas:
    def __init__(self, w, h):
        self.w, self.h = w, h
        self.px = bytearray([250, 250, 250] * w * h)

    def line(self, x0, y0, x1, y1, rgb):
        n = int(max(abs(x1 - x0), abs(y1 - y0))) + 1
        for s in range(n + 1):
            t = s / n
            x, y = int(round(x0 + t * (x1 - x0))), int(round(y0 + t * (y1 - y0)))
            for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1)):
                if 0 <= x + dx < self.w and 0 <= y + dy < self.h:
                    o = 3 * ((y + dy) * self.w + x + dx)
                    self.px[o:o + 3] = bytes(rgb)

    def save_ppm(self, path):
        with open(path, "wb") as f:
            f.write(b"P6 %d %d 255\n" % (self.w, self.h))
            f.write(self.px)


def main():
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    out = sys.argv[1]
    heads = []
    for arg in sys.argv[2:]:
        label, rest = arg.split("=", 1)
        path, _, colour = rest.partition(":")
        colour = colour or "000000"
        rgb = tuple(int(colour[k:k + 2], 16) for k in (0, 2, 4))
        heads.append((label, rgb, *aligned(path)))

    # Panels, 2.2 px per mm: profile (y, z), front (x, z), six sections (x, y).
    ppm = 2.2e3          # profile and front: 2.2 px per mm
    sec_ppm = 1.0e3      # sections: 1 px per mm
    panel_w, panel_h = 560, 800
    sec_w, sec_h = 300, panel_h / 3
    cv = Canvas(2 * panel_w + 2 * sec_w, panel_h)
    labels = []

    def draw(segs, ox, oy, flip_v, rgb, scale=ppm):
        for (u0, v0), (u1, v1) in segs:
            cv.line(ox + u0 * scale, oy - flip_v * v0 * scale, ox + u1 * scale, oy - flip_v * v1 * scale, rgb)

    heights = [("brow +20 mm", 0.020), ("eyes 0 mm", 0.0), ("nose -30 mm", -0.030),
               ("mouth -66 mm", -0.066), ("chin -105 mm", -0.105), ("neck -145 mm", -0.145)]
    for label, rgb, verts, tris in heads:
        # Profile: face to the left (y grows to the right), eyes at (180, 300).
        draw(section(verts, tris, 0, 0.0), 180, 300, 1, rgb)
        draw(front_outline(verts, tris), panel_w + panel_w / 2, 300, 1, rgb)
        # Sections seen from below the chin, face at the top (y grows downwards), the
        # eyes' coronal plane 60 mm under the cell's top.
        for k, (_, z) in enumerate(heights):
            ox = 2 * panel_w + (k % 2) * sec_w + sec_w / 2
            oy = (k // 2) * sec_h + 0.060 * sec_ppm + 20
            draw(section(verts, tris, 2, z), ox, oy, -1, rgb, sec_ppm)
    # Axes: the eyes' height and the eyes' coronal plane.
    for x in range(0, 2 * panel_w, 4):
        cv.line(x, 300, x + 1, 300, (200, 200, 200))
    labels.append((10, 24, "mid-sagittal profile (face left)"))
    labels.append((panel_w + 10, 24, "front outline"))
    labels.append((10, 290, "eyes"))
    for k, (name, _) in enumerate(heights):
        labels.append((2 * panel_w + (k % 2) * sec_w + 10, (k // 2) * sec_h + 20, name))
    y = panel_h - 20 * len(heads) - 10
    legend = [(10, y + 20 * i + 16, f"{label}", rgb) for i, (label, rgb, _, _) in enumerate(heads)]

    with tempfile.TemporaryDirectory() as work:
        ppm_path = os.path.join(work, "s.ppm")
        cv.save_ppm(ppm_path)
        cmd = ["oiiotool", ppm_path]
        for x, yy, text in labels:
            cmd += [f"--text:x={int(x)}:y={int(yy)}:size=18:color=0.2,0.2,0.2:font=DejaVuSans", text]
        for x, yy, text, rgb in legend:
            colour = ",".join(f"{c / 255:.2f}" for c in rgb)
            cmd += [f"--text:x={int(x)}:y={int(yy)}:size=18:color={colour}:font=DejaVuSans", text]
        cmd += ["-o", out]
        subprocess.run(cmd, check=True)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
