#!/usr/bin/env python3
"""Writes a small studio HDR environment made by code (Radiance RGBE, lat-long, +Z up):
a soft sky, a dark floor, a large warm window at the key's side (azimuth 135 deg from +Y
towards +X, i.e. in front of the face to its left), a cool fill on the other side and a
narrow rim strip behind. The figure script renders the head under it; nothing is
downloaded. Usage: make_environment.py OUT.hdr [WIDTH]"""
import math
import struct
import sys


def radiance(theta, phi):
    elev = math.pi / 2 - theta
    # Sky and floor.
    if elev > 0:
        t = elev / (math.pi / 2)
        r, g, b = 0.10 + 0.10 * t, 0.11 + 0.11 * t, 0.13 + 0.14 * t
    else:
        r, g, b = 0.045, 0.040, 0.035
    def patch(az0, el0, half_az, half_el, power, colour):
        daz = (phi - az0 + math.pi) % (2 * math.pi) - math.pi
        x, y = daz / half_az, (elev - el0) / half_el
        d = max(abs(x), abs(y))
        w = 1.0 if d < 0.8 else max(0.0, 1.0 - (d - 0.8) / 0.2)
        return [w * power * c for c in colour]
    for add in (patch(math.radians(135), math.radians(25), math.radians(22), math.radians(16), 5.0, (1.0, 0.93, 0.82)),
                patch(math.radians(-125), math.radians(8), math.radians(28), math.radians(20), 0.9, (0.80, 0.88, 1.0)),
                patch(math.radians(-60), math.radians(22), math.radians(6), math.radians(22), 3.0, (1.0, 1.0, 1.0))):
        r, g, b = r + add[0], g + add[1], b + add[2]
    return r, g, b


def rgbe(r, g, b):
    m = max(r, g, b)
    if m < 1e-32:
        return bytes((0, 0, 0, 0))
    e = math.frexp(m)[1]
    s = 256.0 / (2.0 ** e)
    return bytes((int(r * s), int(g * s), int(b * s), e + 128))


def main():
    if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)  # bad input: the usage, exit 2
    out = sys.argv[1]
    width = int(sys.argv[2]) if len(sys.argv) > 2 else 256
    height = width // 2
    rows = []
    for y in range(height):
        theta = math.pi * (y + 0.5) / height
        row = bytearray()
        for x in range(width):
            phi = (((x + 0.5) / width) - 0.5) * 2 * math.pi  # 0 at +Y, +pi/2 at +X
            row += rgbe(*radiance(theta, phi))
        rows.append(bytes(row))
    with open(out, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n")
        f.write(f"-Y {height} +X {width}\n".encode())
        for row in rows:
            f.write(row)


if __name__ == "__main__":
    main()
