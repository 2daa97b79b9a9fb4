"""How Blender 3.4's Cycles turns a Principled BSDF's random-walk subsurface inputs into the
walk's medium (kernel/closure/bssrdf.h, bssrdf_setup_radius, subsurface_method RANDOM_WALK;
σt = 1 / mean free path in kernel/integrator/subsurface_random_walk.h), and back: the
radius that gives a wanted mean free path. Lengths in any one unit, per channel."""
import math


def _dipole_albedo(albedo, ior):
    """α', the classical dipole's albedo for surface albedo `albedo` with Jensen's F_dr of
    `ior`, by Cycles' own 12-step bisection (the same value to its float precision)."""
    inv_eta = 1 / ior
    f_dr = inv_eta * (-1.440 * inv_eta + 0.710) + 0.668 + 0.0636 * ior
    four_thirds_a = 4 / 3 * (1 + f_dr) / (1 - f_dr)

    def rd(a):
        s = (3 * (1 - a)) ** 0.5
        return 0.5 * a * (1 + math.exp(-four_thirds_a * s)) * math.exp(-s)

    lo, hi = 0.0, 1.0
    for _ in range(12):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if rd(mid) < albedo else (lo, mid)
    return mid


def cycles_mean_free_path(albedo, radius, ior):
    """The mean free path Cycles' walk uses for "Subsurface Radius" `radius`: it reads the
    radius as a diffusion length, mean free path = radius · √(3 (1 − α'))."""
    return [r * (3 * (1 - _dipole_albedo(a, ior))) ** 0.5 for a, r in zip(albedo, radius)]


def cycles_subsurface_radius(albedo, mean_free_path, ior):
    """The "Subsurface Radius" that makes Cycles' walk use `mean_free_path`."""
    return [m / (3 * (1 - _dipole_albedo(a, ior))) ** 0.5 for a, m in zip(albedo, mean_free_path)]
