#include "anim/core/atomic_file.h"
#include "renderer/farm/landmark_finder.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <sstream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "anim/core/input_error.h"
#include "anim/fit/landmark_map.h"
#include "anim/import/mesh_io.h"
#include "anim/model/bones.h"
#include "renderer/farm/trajectory_export.h"
#include "renderer/io/preview.h"
#include "renderer/scene/scene_parser.h"
#include "renderer/trace/frame_renderer.h"

extern char** environ;

namespace facefarm {

namespace fs = std::filesystem;

std::vector<DetectedFace> detect_faces(const std::vector<fs::path>& pngs) {
  std::string detector = std::string(FACEFARM_SOURCE_DIR) + "/scripts/face-api/detect";
  if (const char* env = std::getenv("FACEFARM_FACE_DETECTOR")) detector = env;
  if (!fs::exists(detector)) throw std::runtime_error("the face detector " + detector + " is missing");
  std::vector<std::string> args = {detector};
  for (const auto& p : pngs) args.push_back(p.string());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // stdout through a pipe (the JSON lines); stderr stays the user's (install messages).
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("cannot create a pipe for the face detector");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, detector.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(fds[1]);
  std::string out;
  if (rc == 0) {
    char buf[65536];
    for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) out.append(buf, static_cast<std::size_t>(n));
  }
  close(fds[0]);
  if (rc != 0) throw std::runtime_error("cannot run the face detector " + detector);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(fmt::format("the face detector {} failed (exit status {})", detector,
                                         WIFEXITED(status) ? WEXITSTATUS(status) : -1));
  std::vector<DetectedFace> faces;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    try {
      const auto j = nlohmann::json::parse(line);
      DetectedFace d;
      d.file = j.at("file").get<std::string>();
      d.width = j.at("width").get<int>();
      d.height = j.at("height").get<int>();
      if (!j.at("face").is_null()) {
        const auto& f = j.at("face");
        d.found = true;
        d.score = f.at("score").get<double>();
        const auto& lm = f.at("landmarks");
        if (lm.size() != 68) throw std::runtime_error("expected 68 landmarks");
        for (int i = 0; i < 68; ++i) d.landmarks[i] = {lm[i][0].get<double>(), lm[i][1].get<double>()};
      }
      faces.push_back(d);
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("the face detector printed an unreadable line ({}): {}", e.what(),
                                           line.substr(0, 120)));
    }
  }
  if (faces.size() != pngs.size())
    throw std::runtime_error(fmt::format("the face detector answered for {} of {} images", faces.size(), pngs.size()));
  return faces;
}

namespace {

// The imported head at rest as one triangle mesh, centred on its bounding box (the
// rig is not needed to look at a neutral face, and the head needs no landmarks yet).
struct NeutralHead {
  anim::FrameGeometry geometry;
  std::vector<Vec3> world;       // per welded vertex, metres, centred
  std::vector<bool> skin;        // vertex on a skin / lips face
  std::vector<int> file_vertex;  // welded -> file vertex index (landmark files use file order)
  std::vector<int> welded;       // file vertex -> welded (glTF; empty for OBJ: identity)
  anim::AxisConversion axes;
  Vec3 centre;                   // subtracted from the converted positions, metres
  double extent = 0;             // largest bounding-box side, metres
};

NeutralHead build_neutral_head(const anim::FaceSpec& spec) {
  if (spec.source != "obj" && spec.source != "gltf")
    throw InputError(spec.where, "face.source",
                     "facefarm landmarks finds the landmarks of an imported head: expected obj or gltf, got \"" +
                         spec.source + "\"");
  const anim::ImportedMesh m = spec.source == "obj" ? anim::read_obj(spec.mesh_path) : anim::read_gltf(spec.mesh_path);
  NeutralHead h;
  h.axes = anim::axis_conversion(spec);
  const int nf = static_cast<int>(m.face_sizes.size());
  // Part of every face: the material map (missing names are skin here: only a picture),
  // then the face ranges; "none" leaves the face out.
  std::vector<std::string> part(nf, "skin");
  for (int f = 0; f < nf; ++f) {
    if (spec.part_map.empty() || m.face_groups.empty()) continue;
    auto it = spec.part_map.find(m.group_names[m.face_groups[f]]);
    if (it != spec.part_map.end()) part[f] = it->second;
  }
  for (const auto& r : spec.part_ranges)
    for (long f = std::max(0L, r.first); f <= r.last && f < nf; ++f) part[f] = r.part;
  const std::size_t nv = m.positions.size();
  h.world.resize(nv);
  h.skin.assign(nv, false);
  Vec3 lo{1e30, 1e30, 1e30}, hi = -lo;
  std::vector<int> start(nf + 1, 0);
  for (int f = 0; f < nf; ++f) start[f + 1] = start[f] + m.face_sizes[f];
  for (std::size_t v = 0; v < nv; ++v) h.world[v] = h.axes.apply(m.positions[v]);
  for (int f = 0; f < nf; ++f) {
    if (part[f] == "none") continue;
    for (int k = start[f]; k < start[f + 1]; ++k) {
      const Vec3& p = h.world[m.face_indices[k]];
      for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
      if (part[f] == "skin" || part[f] == "lips") h.skin[m.face_indices[k]] = true;
    }
  }
  if (lo.x > hi.x) throw InputError(spec.where, "face.parts", "every face of the head is left out (\"none\")");
  h.centre = (lo + hi) * 0.5;
  h.extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  for (auto& p : h.world) p -= h.centre;

  anim::FrameMesh mesh;
  mesh.name = "head";
  mesh.deforming = false;
  std::vector<Vec3> normal(nv);
  for (const Vec3& p : h.world) mesh.positions.insert(mesh.positions.end(), {float(p.x), float(p.y), float(p.z)});
  for (int f = 0; f < nf; ++f) {
    if (part[f] == "none") continue;
    anim::SurfacePart sp = anim::SurfacePart::Skin;
    anim::parse_surface_part(part[f], &sp);
    for (int k = start[f] + 1; k + 1 < start[f + 1]; ++k) {  // fan triangulation
      const int a = m.face_indices[start[f]], b = m.face_indices[k], c = m.face_indices[k + 1];
      mesh.triangles.insert(mesh.triangles.end(), {std::uint32_t(a), std::uint32_t(b), std::uint32_t(c)});
      mesh.parts.push_back(sp);
      const Vec3 n = cross(h.world[b] - h.world[a], h.world[c] - h.world[a]);  // area-weighted
      normal[a] += n, normal[b] += n, normal[c] += n;
    }
  }
  for (const Vec3& n0 : normal) {
    const Vec3 n = length(n0) > 0 ? normalize(n0) : Vec3{0, -1, 0};
    mesh.normals.insert(mesh.normals.end(), {float(n.x), float(n.y), float(n.z)});
  }
  h.geometry.meshes.push_back(std::move(mesh));
  // glTF files are welded at load; landmark files count the file's own vertices.
  h.file_vertex.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) h.file_vertex[v] = static_cast<int>(v);
  h.welded = m.file_vertex_to_welded;
  if (!m.file_vertex_to_welded.empty())
    for (int i = static_cast<int>(m.file_vertex_to_welded.size()) - 1; i >= 0; --i)
      h.file_vertex[m.file_vertex_to_welded[i]] = i;
  return h;
}

// The surface point under pixel (x, y) from the P AOV: the pixel itself, else the
// nearest covered pixel of its 5x5 neighbourhood; nullopt off the head.
std::optional<Vec3> surface_point(const Image& img, double x, double y) {
  const int px = img.channel("P.X"), a = img.channel("A");
  const int cx = std::clamp(static_cast<int>(x), 0, img.width - 1), cy = std::clamp(static_cast<int>(y), 0, img.height - 1);
  std::optional<Vec3> best;
  int best_d = 1 << 30;
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      const int u = cx + dx, v = cy + dy;
      if (u < 0 || v < 0 || u >= img.width || v >= img.height) continue;
      if (img.at(u, v, a) < 0.99f) continue;  // silhouette pixels mix head and background
      const int d = dx * dx + dy * dy;
      if (d < best_d) {
        best_d = d;
        best = Vec3{img.at(u, v, px), img.at(u, v, px + 1), img.at(u, v, px + 2)};
      }
    }
  return best;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

int nearest_vertex(const NeutralHead& h, const Vec3& p) {
  int best = -1;
  double bd = 1e30;
  for (std::size_t v = 0; v < h.world.size(); ++v) {
    if (!h.skin[v]) continue;
    const Vec3 d = h.world[v] - p;
    if (dot(d, d) < bd) bd = dot(d, d), best = static_cast<int>(v);
  }
  return best;
}

// File units of a centred world point (inverse of the axis conversion and centring).
Vec3 to_file_units(const NeutralHead& h, const Vec3& w) {
  const Vec3 p = (w + h.centre) / h.axes.scale;
  return h.axes.x_axis * p.x + h.axes.y_axis * p.y + h.axes.z_axis * p.z;
}

}  // namespace

void run_landmark_finder(const LandmarkFinderOptions& o, std::ostream& log) {
  if (fs::path(o.out).extension() != ".toml") throw InputError({}, "--out", "expected a landmarks file NAME.toml");
  if (o.resolution < 64 || o.resolution > 4096) throw InputError({}, "--res", "expected 64..4096 pixels");
  SceneSpec scene = load_scene(o.scene, o.sets);
  const NeutralHead head = build_neutral_head(scene.face);

  // The views: the camera orbits the head about +Z (positive yaw = toward the subject's
  // left), framing the whole head; the scene's lights and materials stay.
  scene.render.width = scene.render.height = o.resolution;
  scene.render.spp = o.spp;
  scene.render.aovs = {"P"};
  scene.render.adaptive_threshold = 0;
  scene.camera.focal_length_mm = 85;
  scene.camera.sensor_width_mm = 36;
  scene.camera.f_stop = 0;
  scene.camera.autofocus_eyes = false;
  const double tan_half_fov = 18.0 / 85.0;
  const fs::path dir = o.images.empty() ? fs::temp_directory_path() / fmt::format("facefarm_landmarks_{}", ::getpid())
                                        : fs::path(o.images);
  fs::create_directories(dir);
  // The views are scratch files unless --images keeps them: removed on every exit path.
  struct RemoveScratch {
    fs::path dir;
    ~RemoveScratch() {
      std::error_code ec;
      if (!dir.empty()) fs::remove_all(dir, ec);
    }
  } scratch{o.images.empty() ? dir : fs::path()};
  auto render_view = [&](const Vec3& look_at, double distance, double yaw, const fs::path& png) {
    const double a = yaw * std::numbers::pi / 180;
    scene.camera.look_at = look_at;
    scene.camera.position = look_at + Vec3{std::sin(a), -std::cos(a), 0} * distance;
    scene.camera.up = {0, 0, 1};
    FrameRenderer renderer(scene);
    renderer.set_geometry(head.geometry);
    Image img = renderer.render(0);
    write_png_preview(png, img, {scene.output.preview_exposure, ToneCurve::Srgb});
    return img;
  };
  // Pass 1: the whole head from the front, to find the face; pass 2 frames the face
  // (its detected box at ~45 % of the image width), so a pixel is a small part of it.
  Vec3 look_at{0, 0, 0};
  double distance = 0.6 * head.extent / tan_half_fov + 0.5 * head.extent;
  {
    const fs::path png = dir / "overview.png";
    const Image overview = render_view(look_at, distance, 0, png);
    const DetectedFace d = detect_faces({png}).front();
    if (!d.found)
      throw std::runtime_error("the detector found no face in the front view of the head; see " + png.string());
    const auto ctr = surface_point(overview, d.landmarks[30][0], d.landmarks[30][1]);  // nose tip
    const int top = 19, bottom = 8;  // brow and chin: the face's height
    const double face_px = std::max(std::abs(d.landmarks[16][0] - d.landmarks[0][0]),
                                    std::abs(d.landmarks[bottom][1] - d.landmarks[top][1]));
    if (ctr) look_at = Vec3{0, 0, ctr->z};  // pivot inside the head at nose height: side views stay framed
    const double face_m = face_px / o.resolution * 2 * distance * tan_half_fov;
    if (face_px >= 8) distance = face_m / (0.9 * tan_half_fov);  // else keep the overview framing
  }
  std::vector<Image> views;
  std::vector<fs::path> pngs;
  for (double yaw : o.yaw_deg) {
    pngs.push_back(dir / fmt::format("view_{:+03.0f}.png", yaw));
    views.push_back(render_view(look_at, distance, yaw, pngs.back()));
  }
  const std::vector<DetectedFace> found = detect_faces(pngs);

  // Back-project every detected landmark of every view; combine per landmark by the
  // per-coordinate median over the views that saw it on the head.
  std::array<Vec3, fit::kLandmarkCount> combined{};
  std::vector<std::array<std::optional<Vec3>, fit::kLandmarkCount>> per_view(views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    log << fmt::format("view {:+.0f} deg: {}\n", o.yaw_deg[v],
                       found[v].found ? fmt::format("face score {:.2f}", found[v].score) : "no face found");
    if (!found[v].found) continue;
    for (int i = 0; i < fit::kLandmarkCount; ++i)
      per_view[v][i] = surface_point(views[v], found[v].landmarks[i][0], found[v].landmarks[i][1]);
  }
  for (int i = 0; i < fit::kLandmarkCount; ++i) {
    std::vector<double> c[3];
    for (const auto& pv : per_view)
      if (pv[i])
        for (int k = 0; k < 3; ++k) c[k].push_back((*pv[i])[k]);
    if (c[0].empty())
      throw std::runtime_error(fmt::format("landmark {} was found on the head in no view; see the images in {}", i,
                                           dir.string()));
    combined[i] = {median(c[0]), median(c[1]), median(c[2])};
  }
  const auto bones = fit::bones_from_landmarks(combined);
  // Agreement per bone: how far each view's own estimate lies from the combined one.
  std::array<double, anim::kBoneCount> spread{};
  std::array<int, anim::kBoneCount> views_used{};
  const auto& recipes = fit::bone_recipes();
  for (const auto& pv : per_view)
    for (int k = 0; k < anim::kBoneCount; ++k) {
      // This view's own estimate of bone k, if it saw every landmark of the bone's recipe.
      Vec3 b;
      bool seen = true;
      for (const auto& [i, w] : recipes[k]) {
        seen &= pv[i].has_value();
        if (pv[i]) b += w * *pv[i];
      }
      if (!seen) continue;
      spread[k] = std::max(spread[k], 1000 * length(b - bones[k]));
      ++views_used[k];
    }
  // The scene's own landmarks (a hand-made file), if any, for comparison.
  std::optional<std::array<Vec3, anim::kBoneCount>> existing;
  if (!scene.face.landmarks_file.empty() || !scene.face.landmark_vertices.empty() ||
      !scene.face.landmark_positions.empty()) {
    const anim::LandmarkSource src = anim::read_landmarks(scene.face);
    std::array<Vec3, anim::kBoneCount> e{};
    for (int b = 0; b < anim::kBoneCount; ++b) {
      if (src.vertex[b] >= 0) {
        const std::size_t count = head.welded.empty() ? head.world.size() : head.welded.size();
        if (static_cast<std::size_t>(src.vertex[b]) >= count)
          throw InputError(src.where[b], "landmarks." + std::string(anim::kBoneNames[b]),
                           fmt::format("vertex index {} out of range (the mesh has {} vertices, 0-based)",
                                       src.vertex[b], count));
        e[b] = head.world[head.welded.empty() ? src.vertex[b] : head.welded[src.vertex[b]]];
      } else {
        e[b] = head.axes.apply(src.position[b]) - head.centre;
      }
    }
    existing = e;
  }

  std::ostringstream toml, csv;
  toml << fmt::format("# The 21 bone landmarks of {} found by `facefarm landmarks` ({} views at {} deg yaw,\n"
                      "# {}x{} px, {} spp; detector scripts/face-api/detect, 68 Multi-PIE points back-projected\n"
                      "# through the P AOV, median over views, mapped as in anim/fit/landmark_map.h), as 0-based\n"
                      "# vertex indices in the file's vertex order: the nearest skin vertex to each site.\n",
                      scene.face.mesh_path.filename().string(), views.size(),
                      fmt::join(o.yaw_deg, "/"), o.resolution, o.resolution, o.spp);
  toml << "[landmarks]\n";
  csv << "bone,vertex,x,y,z,views,spread_mm,existing_distance_mm\n";
  double sum_d = 0, max_d = 0, max_spread = 0;
  for (int b = 0; b < anim::kBoneCount; ++b) {
    const int v = nearest_vertex(head, bones[b]);
    const Vec3 f = to_file_units(head, head.world[v]);
    const double d = existing ? 1000 * length(head.world[v] - (*existing)[b]) : NAN;
    if (existing) sum_d += d, max_d = std::max(max_d, d);
    max_spread = std::max(max_spread, spread[b]);
    toml << fmt::format("\"{}\" = {}  # file units: [{:.2f}, {:.2f}, {:.2f}]; views agree within {:.1f} mm{}\n",
                        anim::kBoneNames[b], head.file_vertex[v], f.x, f.y, f.z, spread[b],
                        existing ? fmt::format("; {:.1f} mm from the scene's landmark", d) : "");
    csv << fmt::format("{},{},{:.6g},{:.6g},{:.6g},{},{:.4g},{:.4g}\n", anim::kBoneNames[b], head.file_vertex[v], f.x,
                       f.y, f.z, views_used[b], spread[b], d);
  }
  if (!o.report.empty()) write_file_atomically(o.report, [&](std::ostream& s) { s << csv.str(); });
  write_file_atomically(o.out, [&](std::ostream& s) { s << toml.str(); });
  log << fmt::format("wrote {}: views agree within {:.1f} mm (worst bone)", o.out, max_spread);
  if (existing)
    log << fmt::format("; distance to the scene's landmarks: mean {:.1f} mm, max {:.1f} mm", sum_d / anim::kBoneCount,
                       max_d);
  log << "\n";
}

CLI::App* add_landmarks_subcommand(CLI::App& app, LandmarkFinderOptions& o) {
  auto* lm = app.add_subcommand("landmarks", "Find the 21 bone landmarks of an imported head (renders, detects)");
  lm->add_option("scene", o.scene, "Scene with the imported head (TOML)")->required();
  lm->add_option("--set", o.sets, "Override a scene key: key.path=value (repeatable)")->take_all();
  lm->add_option("--out", o.out, "Landmarks file to write (.toml)")->required();
  lm->add_option("--report", o.report, "Per-bone agreement report (CSV)");
  lm->add_option("--images", o.images, "Keep the rendered views in this folder");
  lm->add_option("--res", o.resolution, "View size in pixels (square, default 400)");
  lm->add_option("--spp", o.spp, "Samples per pixel of the views (default 16)")->check(CLI::Range(1, 4096));
  return lm;
}

}  // namespace facefarm
