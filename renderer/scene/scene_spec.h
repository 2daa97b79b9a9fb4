#pragma once
// The validated scene: everything a render needs, parsed from one TOML file plus
// --set overrides. World space is the face frame in metres (+X subject's left,
// -Y out of the face toward the default camera, +Z up).
#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "anim/model/animation_spec.h"
#include "anim/rig/face_spec.h"
#include "anim/core/vec3.h"

namespace facefarm {

using Rgb = std::array<double, 3>;  // linear Rec.709 RGB

struct CameraSpec {
  // Default: a head-and-shoulders portrait of the built-in head, chin in view.
  Vec3 position{0, -0.72, -0.015};  // metres
  Vec3 look_at{0, 0, -0.015};       // metres
  Vec3 up{0, 0, 1};
  double focal_length_mm = 85.0;   // with sensor_width_mm gives the horizontal fov
  double sensor_width_mm = 36.0;   // full-frame width
  double f_stop = 0.0;             // 0 = pinhole; else aperture diameter = f / N
  double focus_distance_m = 0.0;   // 0 = distance to look_at
  bool autofocus_eyes = false;     // focus on the midpoint between the eyes
};

struct LightSpec {
  std::string name;
  std::string type = "rect";       // "rect" | "disc" | "sphere"
  Vec3 position{0, -1, 0.5};       // metres: centre
  Vec3 look_at{0, 0, 0};           // rect/disc face this point
  double width_m = 0.5;            // rect: width; disc/sphere: radius in radius_m
  double height_m = 0.5;
  double radius_m = 0.1;
  Rgb colour{1, 1, 1};             // linear RGB, multiplied by intensity
  double intensity = 10.0;         // emitted radiance scale, W·sr⁻¹·m⁻² per channel
  bool two_sided = false;
};

struct EnvironmentSpec {
  std::string type = "constant";   // "constant" | "map" | "none"
  Rgb colour{0.02, 0.02, 0.025};   // constant radiance
  std::filesystem::path map_path;  // lat-long EXR/HDR
  double intensity = 1.0;
  double rotation_deg = 0.0;       // about +Z
  bool visible_to_camera = true;
};

struct MaterialSpec {
  std::string name;                // "skin", "lips", "sclera", ... or a user name
  std::string type = "diffuse";    // "diffuse" | "conductor" | "dielectric" | "skin"
  Rgb albedo{0.8, 0.8, 0.8};       // diffuse reflectance
  double roughness = 0.5;          // GGX alpha = roughness²
  double ior = 1.4;
  Rgb eta{0.2, 0.9, 1.1};          // conductor complex IOR
  Rgb k{3.9, 2.4, 2.2};
  Rgb mean_free_path_mm{1.2, 0.5, 0.25};  // skin: per channel
  Rgb emission{0, 0, 0};           // emitted radiance, W·sr⁻¹·m⁻² (both sides; found by
                                   // BSDF sampling only, meant for test scenes)
  std::string pattern = "none";    // "none" | "iris" | "sclera": procedural eye detail
  bool shadow_transparent = false; // shadow rays pass through (the cornea)
  double bump = 0.0;               // pore relief: normal slope amplitude, 0 = off, [0, 2]
  double bump_scale_mm = 0.35;     // pore feature size, mm, (0, 10]
  // hair: melanin concentrations (per fibre radius), azimuthal roughness, scale tilt
  double eumelanin = 1.3, pheomelanin = 0.0, azimuthal_roughness = 0.3, tilt_deg = 2.0;
};

struct RenderSpec {
  int width = 640, height = 480;   // pixels
  int spp = 64;                    // samples per pixel
  int max_depth = 8;               // scattering vertices per path (1 = direct light only)
  int rr_start_depth = 3;          // Russian roulette from this depth on
  int skin_camera_walks = 3;       // subsurface walks at a camera-visible skin point (1 or 3)
  double clamp = 0.0;              // 0 = off; else max sample luminance
  std::uint64_t seed = 1;
  int threads = 0;                 // 0 = all cores
  int tile_size = 16;
  std::string filter = "gaussian"; // "box" | "gaussian" | "blackman-harris"
  double filter_radius_px = 1.5;
  bool mis = true;
  std::vector<std::string> aovs;   // "albedo", "N", "Z", "P", "material", "samples", "variance"
  double adaptive_threshold = 0.0; // 0 = off
  double shutter = 0.0;            // motion blur: open fraction of the frame interval,
                                   // centred on the frame time; 0 = off
};

struct OutputSpec {
  std::filesystem::path directory = "output";   // root, relative to the working dir
  std::string shot = "default";
  std::string name = "frame";
  std::string compression = "zip";  // "zip" | "piz" | "dwaa" | "none"
  std::string frames;               // default frame range; empty = whole timeline
  bool preview = true;              // also write <name>.<frame>.png (8-bit sRGB)
  double preview_exposure = 0.0;    // stops, for the PNG preview (and videos) only
  std::string tone_map = "filmic";  // "filmic" (ACES fit) | "srgb" (clamp): previews only
  // Seconds after which another host's unrefreshed frame claim counts as abandoned
  // (parallel workers on a shared folder; claims of dead local processes go at once).
  double claim_timeout_s = 600.0;
};

// [sweep]: a parameter grid declared in the scene (`facefarm sweep` without --vary).
struct SweepAxisSpec {
  std::string key;                  // any scene key path, as for --set
  std::vector<std::string> values;  // each as TOML text ("0.5", "\"fear\"", "[64, 64]")
};
struct SweepSpec {
  std::vector<SweepAxisSpec> vary;  // [[sweep.vary]] key, values: the grid's axes, in order
  int sample = 0;                   // 0 = every point; else that many evenly spaced points
  int frame = -1;                   // contact-sheet frame; -1 = the apex
  std::vector<std::string> bones;   // overlay plot bones; empty = lip.corner.l, brow.inner.l
};

struct SceneSpec {
  std::filesystem::path source_file;  // the scene file as given
  std::filesystem::path base_dir;     // the folder its relative paths are read from
  std::string source_hash;            // hash of the resolved scene (after --set)
  std::string resolved_toml;          // the resolved scene, for manifests/metadata
  CameraSpec camera;
  std::vector<LightSpec> lights;
  EnvironmentSpec environment;
  std::map<std::string, MaterialSpec> materials;  // by name
  // Surface part ("skin", ...) -> material name; defaults map each part to itself.
  std::map<std::string, std::string> part_materials;
  anim::FaceSpec face;
  anim::AnimationSpec animation;
  RenderSpec render;
  OutputSpec output;
  SweepSpec sweep;
};

}  // namespace facefarm
