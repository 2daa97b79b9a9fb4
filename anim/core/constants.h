#pragma once
// Mathematical constants of the animation side (double precision; the renderer's float
// ones are in renderer/core/math.h).
namespace facefarm::anim {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace facefarm::anim
