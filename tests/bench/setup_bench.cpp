// Where a render process spends its time before the first sample, phase by phase, for
// one scene: parse, head (build or import), rig weights, subdivision tables, the whole
// FacePipeline as a render builds it (rig cache included), the first frame's geometry,
// and the renderer with its BVH. Prints one JSON object; seconds of wall time and of
// process CPU time (the CPU figure is what to read on a loaded machine).
// Usage: setup_bench SCENE.toml [--set key=value]...
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <sys/resource.h>

#include "anim/head/head_builder.h"
#include "anim/import/mesh_io.h"
#include "anim/rig/face_pipeline.h"
#include "anim/rig/rig.h"
#include "anim/rig/subdivision.h"
#include "renderer/farm/malloc_tuning.h"
#include "renderer/scene/scene_parser.h"
#include "renderer/trace/frame_renderer.h"

namespace {

double cpu_seconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Times phases in order; each entry is (name, wall s, CPU s).
struct PhaseClock {
  std::vector<std::tuple<std::string, double, double>> phases;
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  double cpu = cpu_seconds();
  void lap(const std::string& name) {
    const auto now = std::chrono::steady_clock::now();
    const double c = cpu_seconds();
    phases.emplace_back(name, std::chrono::duration<double>(now - wall).count(), c - cpu);
    wall = now, cpu = c;
  }
};

}  // namespace

int main(int argc, char** argv) {
  facefarm::reexec_with_malloc_tuning(argv);  // as the facefarm executable does
  namespace fa = facefarm::anim;
  if (argc < 2) {
    std::fprintf(stderr, "usage: setup_bench SCENE.toml [--set key=value]...\n");
    return 2;
  }
  const std::string path = argv[1];
  std::vector<std::string> sets;
  for (int i = 2; i + 1 < argc; i += 2)
    if (std::string(argv[i]) == "--set") sets.emplace_back(argv[i + 1]);
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  PhaseClock clock;
  const facefarm::SceneSpec scene =
      facefarm::parse_scene(text, path, std::filesystem::path(path).parent_path(), sets);
  clock.lap("parse");
  // The pieces one by one (uncached), to see where an uncached setup goes.
  const fa::FaceModel model =
      scene.face.source == "builtin" ? fa::build_default_head(scene.face.identity) : fa::import_face(scene.face);
  clock.lap("head");
  { const fa::Rig rig(model, fa::default_bone_radii()); }
  clock.lap("rig_weights");
  {
    std::vector<fa::Subdivider> subdividers;
    for (const auto& cage : model.meshes) subdividers.emplace_back(cage, scene.face.subdivision_level);
  }
  clock.lap("subdivision_tables");
  // What a render process does: the pipeline (with the rig cache when enabled), the
  // first frame's geometry, the renderer and its BVH.
  fa::FacePipeline pipeline(scene.face, scene.animation);
  clock.lap("pipeline");
  const fa::FrameGeometry geometry = pipeline.geometry_at(0.0);
  clock.lap("first_geometry");
  facefarm::FrameRenderer renderer(scene);
  renderer.set_geometry(geometry);
  clock.lap("renderer_bvh");

  std::printf("{\"scene\": \"%s\"", path.c_str());
  double wall_total = 0, cpu_total = 0, wall_process = 0, cpu_process = 0;
  for (const auto& [name, wall, cpu] : clock.phases) {
    std::printf(", \"%s\": [%.4f, %.4f]", name.c_str(), wall, cpu);
    wall_total += wall, cpu_total += cpu;
    // A render process runs parse + pipeline + first geometry + renderer.
    if (name == "parse" || name == "pipeline" || name == "first_geometry" || name == "renderer_bvh")
      wall_process += wall, cpu_process += cpu;
  }
  std::printf(", \"setup\": [%.4f, %.4f]}\n", wall_process, cpu_process);
  return 0;
}
