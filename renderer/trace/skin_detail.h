#pragma once
// Fine skin relief made by code: pores and fine wrinkles as a perturbation of the shading
// normal on the limit surface (bump mapping of a procedural height field), no geometry.
// World space, metres.
#include "renderer/core/math.h"

namespace facefarm::anim {
struct WrinkleField;
}

namespace facefarm {

// Height field of the relief at p, dimensionless in about [-1, 1]; features `scale_m`
// across (pores a fraction of it, a coarser mottle at 4 × scale).
float pore_height(const Vec3f& p, float scale_m);

// The shading normal tilted by the relief's slope: n' ∝ ns − amplitude · ∇ₜh · scale,
// ∇ₜ the gradient in the tangent plane, by central differences 0.1 × scale wide.
// amplitude 0 returns ns unchanged (bit-exact).
Vec3f perturb_normal(const Vec3f& ns, const Vec3f& p, float amplitude, float scale_m);

// The shading normal tilted by the slope of the AU-driven wrinkles (anim/rig/wrinkles.h)
// at rest-face point p_face (face frame, metres): n' ∝ ns − ∇ₜh, h the field's height in
// metres at this frame's activations (one per wrinkle). Where the field is flat the
// normal is returned unchanged (bit-exact).
Vec3f perturb_normal_by_wrinkles(const Vec3f& ns, const Vec3f& p_face, const anim::WrinkleField& field,
                                 const float* activation);

}  // namespace facefarm
