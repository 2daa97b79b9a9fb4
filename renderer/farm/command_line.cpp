#include "renderer/farm/command_line.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>
#include <tuple>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "anim/calibrate/calibrate.h"
#include "anim/core/input_error.h"
#include "anim/import/mesh_export.h"
#include "renderer/farm/batch.h"
#include "renderer/farm/scene_info.h"
#include "renderer/farm/shot_job.h"
#include "renderer/farm/status.h"
#include "renderer/scene/scene_parser.h"

namespace facefarm {

namespace {

// Shorthand flags become scene overrides, applied after the user's --set values.
std::vector<std::string> scene_overrides(const CommandLineOptions& o) {
  std::vector<std::string> sets = o.sets;
  if (!o.out_dir.empty()) {
    std::ostringstream quoted;  // a TOML string literal, whatever the folder is called
    quoted << toml::value<std::string>(o.out_dir);
    sets.push_back("output.directory=" + quoted.str());
  }
  if (o.spp > 0) sets.push_back("render.spp=" + std::to_string(o.spp));
  if (o.threads >= 0) sets.push_back("render.threads=" + std::to_string(o.threads));
  if (o.claim_timeout > 0) sets.push_back(fmt::format("output.claim_timeout={}", o.claim_timeout));
  if (!o.resolution.empty()) {
    // WIDTHxHEIGHT and nothing else; the range is checked as render.resolution.
    long w = 0, h = 0;
    char tail = 0;
    if (std::sscanf(o.resolution.c_str(), "%ldx%ld%c", &w, &h, &tail) != 2)
      throw facefarm::InputError({}, "--res", "expected WIDTHxHEIGHT in pixels (e.g. 1920x1080), got \"" + o.resolution + "\"");
    sets.push_back(fmt::format("render.resolution=[{}, {}]", w, h));
  }
  return sets;
}

}  // namespace

void define_command_line(CLI::App& app, CommandLineOptions& o) {

  auto* render = app.add_subcommand("render", "Render a scene's frames to an EXR sequence");
  auto* info = app.add_subcommand("info", "Validate a scene and print a summary (no rendering)");
  auto* batch = app.add_subcommand("batch", "Render the scene once per emotion, then videos, contact sheet, plots, report");
  auto* sweep = app.add_subcommand("sweep", "Render a grid of scene-key values, then videos, contact sheet, overlay plot, report");
  std::map<CLI::App*, std::vector<CLI::Option*>> scene_keys;  // the options that change the scene
  for (auto* sub : {render, info, batch, sweep}) {
    scene_keys[sub].push_back(sub->add_option("scene", o.scene, "Scene file (TOML)")->required(sub != render));
    sub->add_option("--frames", o.job.frames, "Frame range: 1-100, 1-100x2, 1,5,10-20")
        ->check([](const std::string& v) { return v.empty() ? "expected a frame range, got an empty string" : ""; });
    sub->add_option("--chunk", o.job.chunk, "Only chunk K of N of the frame range (K/N)");
    scene_keys[sub].push_back(sub->add_option("--set", o.sets, "Override a scene key: key.path=value (repeatable)")->take_all());
    // Given twice, the later value wins (a wrapper's defaults are overridden by appending).
    auto* out = sub->add_option("--out", o.out_dir, "Output root folder (output.directory)");
    auto* spp = sub->add_option("--spp", o.spp, "Samples per pixel (render.spp)")->check(CLI::Range(1, 1 << 20));
    auto* res = sub->add_option("--res", o.resolution, "Resolution WxH (render.resolution)");
    auto* threads = sub->add_option("--threads", o.threads, "Threads, 0 = all cores (render.threads)")->check(CLI::Range(0, 1024));
    for (auto* opt : {out, spp, res, threads}) opt->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    scene_keys[sub].push_back(spp);
    scene_keys[sub].push_back(res);
  }
  for (auto* sub : {render, batch, sweep}) {
    sub->add_flag("--overwrite", o.job.overwrite, "Render frames whose file already exists");
    sub->add_option("--claim-timeout", o.claim_timeout,
                    "Seconds before another host's unrefreshed frame claim is taken over (output.claim_timeout)")
        ->check(CLI::PositiveNumber);
  }
  batch->add_option("--emotions", o.emotions, "all, or emotion names: joy,fear,...");
  sweep->add_option("--vary", o.sweep.vary, "KEY=V1,V2,... (repeatable; values read like --set)");
  sweep->add_option("--sample", o.sweep.sample, "Only N evenly spaced points of the grid")->check(CLI::Range(1, 1000000));
  auto* sweep_frame = sweep->add_option("--frame", o.sweep.frame, "Contact-sheet frame (default: the apex)")->check(CLI::NonNegativeNumber);
  sweep->add_flag("--apex", o.apex, "Contact sheet at each point's apex")->excludes(sweep_frame);
  sweep->add_option("--bones", o.sweep.bones, "Bones overlaid in the trajectory plot (comma-separated)")->delimiter(',');
  for (auto* sub : {batch, sweep}) {
    auto* no_finish = sub->add_flag("--no-finish", o.no_finish, "Only render the frames (farm tasks)");
    sub->add_flag("--finish-only", o.finish_only, "Only write videos, sheets, plots, report from the frames on disk")
        ->excludes(no_finish);
  }

  auto* encode = app.add_subcommand("encode", "Tone-map a shot folder's EXR sequence into an H.264 MP4 (ffmpeg)");
  encode->add_option("shot_dir", o.shot_dir, "Shot folder with <name>.<frame>.exr")->required();
  encode->add_option("--fps", o.encode.fps, "Frames per second (default: the frames' metadata)")->check(CLI::Range(0.001, 1000.0));
  encode->add_option("--out", o.encode.out, "Output .mp4 (default: SHOT_DIR/<shot>.mp4)");
  encode->add_option("--exposure", o.exposure, "Exposure in stops (default: the shot's output.preview_exposure)");
  encode->add_option("--lossless", o.encode.lossless, "Also a lossless copy: png (sequence) or ffv1 (.mkv)")
      ->check(CLI::IsMember({"png", "ffv1"}));
  encode->add_option("--preview", o.encode.preview, "Also an animated preview: webp or gif")->check(CLI::IsMember({"webp", "gif"}));
  render->add_flag("!--no-trajectories", o.job.export_trajectories,
                   "Do not write trajectory.csv and its plots next to the frames");
  render->add_flag("--finish-only", o.finish_only,
                   "Only write the shot's MP4, trajectory plots and index.html from the frames on disk");
  // Frames again from a shot's record: the scene is the manifest's, so nothing may change it.
  auto* from_manifest = render->add_option("--from-manifest", o.from_manifest.manifest,
                                           "Render frames again from SHOT_DIR/manifest.json into --out "
                                           "(default SHOT_DIR/from_manifest), every input checked against it");
  for (auto* key : scene_keys[render]) from_manifest->excludes(key);
  from_manifest->excludes("--claim-timeout");
  render->add_flag("--any-version", o.from_manifest.any_version,
                   "With --from-manifest: render even if another facefarm version wrote the manifest")
      ->needs(from_manifest);

  auto* status = app.add_subcommand("status", "Done / in-progress / failed / missing frames per shot; exit 3 while any are not done");
  status->add_option("job_dir", o.job_dir, "A shot folder or a folder of shot folders")->required();

  auto* submit = app.add_subcommand("submit", "Write Slurm sbatch scripts (job array + finishing job) and submit them");
  submit->add_option("command", o.slurm.command, "render, batch or sweep")->required()
      ->check(CLI::IsMember({"render", "batch", "sweep"}));
  submit->add_option("scene", o.scene, "Scene file (TOML)")->required();
  submit->add_flag("--slurm", o.slurm_flag, "Submit to Slurm (the only scheduler supported)");
  submit->add_option("--chunks", o.slurm.chunks, "Array tasks: task i renders --chunk i+1/N")->check(CLI::Range(1, 100000));
  submit->add_option("--partition", o.slurm.partition, "Slurm partition (default: the cluster's)");
  submit->add_option("--time", o.slurm.time_limit, "Time limit per task, Slurm syntax (e.g. 2:00:00)");
  submit->add_option("--cpus-per-task", o.slurm.cpus_per_task, "CPUs per task (also the tasks' --threads)")
      ->check(CLI::Range(1, 1024));
  submit->add_flag("--dry-run", o.slurm.dry_run, "Print the scripts and sbatch command lines; submit and write nothing");
  // The options that decide where the job goes; everything else passes through to the tasks.
  submit->add_option("--set", o.sets, "Override a scene key (passed to the tasks)")->take_all();
  submit->add_option("--out", o.out_dir, "Output root folder (passed to the tasks)");
  submit->allow_extras();

  auto* trajectory = app.add_subcommand("trajectory", "Export bone trajectories (CSV, face units) of a scene's timeline");
  trajectory->add_option("scene", o.scene, "Scene file (TOML)")->required();
  trajectory->add_option("--set", o.sets, "Override a scene key: key.path=value (repeatable)")->take_all();
  auto* bones = trajectory->add_option("--bones", o.trajectory_bones.bones, "Bone names (comma-separated)")->delimiter(',');
  trajectory->add_option("--group", o.trajectory_bones.group, "A bone group of the paper's Fig. 5 (1-8)")->excludes(bones);
  trajectory->add_option("--csv", o.csv, "Output CSV file")->required();
  trajectory->add_option("--samples", o.samples, "Evenly spaced samples (>= 2); default one per frame");

  auto* mesh = app.add_subcommand("mesh", "Write the deformed face of one frame as OBJ (normals, UVs, parts)");
  mesh->add_option("scene", o.scene, "Scene file (TOML)")->required();
  mesh->add_option("--set", o.sets, "Override a scene key: key.path=value (repeatable)")->take_all();
  mesh->add_option("--frame", o.mesh_frame, "Frame number (time = frame / fps)")->required()->check(CLI::NonNegativeNumber);
  mesh->add_option("--level", o.mesh_level, "0 = deformed cage, 1-4 = subdivided limit surface; default: the scene's")
      ->check(CLI::Range(0, 4));
  mesh->add_option("--out", o.mesh_out, "Output .obj file")->required();

  auto* calibrate = app.add_subcommand("calibrate", "Measure an AU table from expression shapes of the scene's head");
  calibrate->add_option("scene", o.scene, "Scene file (TOML) whose [face] is the shapes' head")->required();
  calibrate->add_option("--set", o.sets, "Override a scene key: key.path=value (repeatable)")->take_all();
  calibrate->add_option("--shapes", o.shapes, "Folder of NAME.obj with the head's topology, or a .gltf/.glb with morph targets "
                                              "(default: the head's own morph targets)");
  calibrate->add_option("--map", o.mapping, "AU -> shapes mapping (TOML; default: ICT-FaceKit's table)");
  calibrate->add_option("--base", o.base_table, "AU table for AUs without shapes (default: the built-in table)");
  calibrate->add_flag("--no-symmetrize", o.no_symmetrize, "Keep the scans' left/right asymmetry");
  calibrate->add_option("--out", o.table_out, "Output AU table (.toml)")->required();
  facefarm::add_fit_subcommand(app, o.fit);
  facefarm::add_landmarks_subcommand(app, o.landmarks);
}

int run_command(CommandLineOptions& o) {
  if (o.command == "status") return facefarm::print_job_status(o.job_dir, std::cout);
  if (o.command == "fit" || o.command == "landmarks") {
    if (o.command == "fit") facefarm::run_fit_command(o.fit, std::cout);
    else facefarm::run_landmark_finder(o.landmarks, std::cout);
    return 0;
  }
  if (o.command == "encode") {
    if (!std::isnan(o.exposure)) o.encode.exposure = o.exposure;
    facefarm::encode_shot(o.shot_dir, o.encode);
    return 0;
  }
  if (o.command == "batch" || o.command == "sweep") {
    if (o.apex) o.sweep.frame = -1;
    const facefarm::ShotJob job =
        o.command == "batch" ? facefarm::plan_batch(o.scene, scene_overrides(o), o.emotions, o.job.command_line)
                             : facefarm::plan_sweep(o.scene, scene_overrides(o), o.sweep, o.job.command_line);
    facefarm::run_shot_job(job, {o.job, !o.finish_only, !o.no_finish});
    return 0;
  }
  if (!o.from_manifest.manifest.empty()) {
    auto& m = o.from_manifest;
    std::tie(m.frames, m.chunk, m.out, m.threads, m.overwrite, m.command_line) =
        std::tie(o.job.frames, o.job.chunk, o.out_dir, o.threads, o.job.overwrite, o.job.command_line);
    facefarm::render_from_manifest(m);
    return 0;
  }
  const facefarm::SceneSpec scene = facefarm::load_scene(o.scene, scene_overrides(o));
  if (o.command == "submit") {
    if (!o.slurm_flag) throw facefarm::InputError({}, "--slurm", "expected --slurm (the only scheduler facefarm submits to)");
    o.slurm.scene = o.scene;
    const auto submit_at = std::find(o.arguments.begin(), o.arguments.end(), std::string("submit"));
    facefarm::complete_submission(o.slurm, facefarm::shot_dir(scene), std::vector<std::string>(submit_at + 1, o.arguments.end()));
    facefarm::submit_to_slurm(o.slurm, std::cout);
  } else if (o.command == "calibrate") {
    facefarm::anim::CalibrationOptions c;
    c.face = scene.face;
    c.shapes = o.shapes;
    if (!o.mapping.empty()) c.mapping = o.mapping;
    if (!o.base_table.empty()) c.base_table = o.base_table;
    c.symmetrize = !o.no_symmetrize;
    c.command_line = o.job.command_line;
    facefarm::anim::run_calibrate(c, o.table_out, std::cout);
  } else if (o.command == "info") {
    facefarm::print_scene_info(scene, o.job, std::cout);
  } else if (o.command == "mesh") {
    facefarm::anim::export_mesh_obj(scene.face, scene.animation, o.mesh_frame / scene.animation.fps,
                                    o.mesh_level, o.mesh_out);
  } else if (o.command == "trajectory") {
    const facefarm::anim::Timeline timeline(scene.animation);
    facefarm::resolve_trajectory_bones(o.trajectory_bones);  // validates before writing
    facefarm::write_trajectory_csv(timeline, o.trajectory_bones, std::filesystem::path(o.csv), o.samples);
  } else if (o.finish_only) {
    facefarm::run_shot_job(facefarm::single_shot_job(scene, o.job.command_line), {o.job, false, true});
  } else {
    facefarm::run_render_job(scene, o.job);
  }
  return 0;
}

}  // namespace facefarm
