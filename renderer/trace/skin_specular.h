#pragma once
// The specular layer of skin (see skin.h): kept apart so bsdfs.h can hold it without
// the random walk's Embree dependency. Implemented in skin.cpp.
#include "renderer/core/math.h"
#include "renderer/core/sampling.h"

namespace facefarm {

// Two GGX reflection lobes (alphas alpha1, alpha2, the second weighted lobe2_weight)
// with dielectric Fresnel of relative IOR eta, in the local shading frame (+Z normal).
// Conventions of bsdfs.h: eval = f·|cos θi|, pdf per solid angle, sample weight f·cos/pdf.
// Two-sided: directions below the surface are mirrored up.
struct SkinSpecular {
  float alpha1 = 0.11f, alpha2 = 0.34f;
  float lobe2_weight = 0.15f;
  float eta = 1.4f;
  float eval(const Vec3f& wo, const Vec3f& wi) const;
  float pdf(const Vec3f& wo, const Vec3f& wi) const;
  // uc chooses the lobe, u the visible normal.
  bool sample(const Vec3f& wo, float uc, Point2f u, Vec3f* wi, float* pdf, float* weight) const;
};

}  // namespace facefarm
