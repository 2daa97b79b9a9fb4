#!/usr/bin/env python3
"""Checks tests/bench/cycles_medium.py on the row-6 skin (albedo 0.62 / 0.43 / 0.34, mean free
paths 1.2 / 0.5 / 0.25 mm, IOR 1.4). The expected figures were worked out by hand from
Cycles 3.4's bssrdf_setup_radius (F_dr 0.5295, 4A/3 4.334; α' 0.99048 / 0.96411 / 0.93286)."""
import os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cycles_medium import cycles_mean_free_path, cycles_subsurface_radius  # noqa: E402

ALBEDO, MFP, IOR = [0.62, 0.43, 0.34], [1.2, 0.5, 0.25], 1.4
failures = []


def close(name, got, want, rel):
    for g, w in zip(got, want):
        if abs(g - w) > rel * abs(w):
            failures.append(f"{name}: got {got}, expected {want} within {rel:.1%}")
            return


# The defect of the old bench: facefarm's mean free paths passed as radii gave Cycles a
# medium 0.17 / 0.33 / 0.45 times as long in mean free path.
close("Cycles' mean free path for radius = facefarm's mfp", cycles_mean_free_path(ALBEDO, MFP, IOR), [0.2028, 0.1641, 0.1122], 0.002)
radius = cycles_subsurface_radius(ALBEDO, MFP, IOR)
close("radius for facefarm's mfp", radius, [7.100, 1.524, 0.557], 0.002)
close("mean free path of that radius", cycles_mean_free_path(ALBEDO, radius, IOR), MFP, 1e-9)
print("\n".join(failures) or "ok: radius %s mm" % ", ".join(f"{r:.3f}" for r in radius))
sys.exit(1 if failures else 0)
