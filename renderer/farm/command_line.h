#pragma once
// The facefarm command line: every subcommand's options parsed into one CommandLineOptions struct,
// and the dispatch of a parsed, validated CommandLineOptions to the subsystem that does the work.
// main.cpp only parses, validates and maps exceptions to exit codes.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "renderer/farm/encode.h"
#include "renderer/farm/fit_command.h"
#include "renderer/farm/from_manifest.h"
#include "renderer/farm/landmark_finder.h"
#include "renderer/farm/render_job.h"
#include "renderer/farm/slurm.h"
#include "renderer/farm/sweep.h"
#include "renderer/farm/trajectory_export.h"

namespace facefarm {

struct CommandLineOptions {
  std::vector<std::string> arguments;  // argv as given (submit passes its tail to the tasks)
  std::string command;                // the subcommand's name
  std::string scene;
  std::vector<std::string> sets;      // --set key=value, in order
  facefarm::RenderJobOptions job;
  facefarm::FromManifestOptions from_manifest;  // render --from-manifest (renderer/farm/from_manifest.h)
  // Shorthands, turned into --set overrides so they are validated like scene keys.
  std::string out_dir, resolution;
  int spp = 0, threads = -1;
  double claim_timeout = 0;
  // status: the shot or job folder.
  std::string job_dir;
  // submit: the command the array tasks run, and the Slurm settings.
  facefarm::SlurmSubmission slurm;
  bool slurm_flag = false;
  // trajectory: which bones, where, how many samples (0 = one per frame).
  facefarm::TrajectorySelection trajectory_bones;
  std::string csv;
  int samples = 0;
  // mesh: which frame, which surface (-1 = the scene's level, 0 = the cage), where.
  int mesh_frame = 0, mesh_level = -1;
  std::string mesh_out;
  // calibrate: expression shapes, AU -> shapes mapping, base table, output table.
  std::string shapes, mapping, base_table, table_out;
  bool no_symmetrize = false;
  facefarm::FitCommandOptions fit;    // fit: tracks -> emotion table (renderer/farm/fit_command.h)
  facefarm::LandmarkFinderOptions landmarks;  // landmarks: found on an imported head (landmark_finder.h)
  // encode: the shot folder and the video options.
  std::string shot_dir;
  facefarm::EncodeOptions encode;
  double exposure = std::nan("");
  // batch / sweep: which shots, and which phases (render, finish) run.
  std::string emotions = "all";
  facefarm::SweepRequest sweep;
  bool apex = false, no_finish = false, finish_only = false;
};

// Adds every subcommand and option to `app`, bound to the fields of `o`.
void define_command_line(CLI::App& app, CommandLineOptions& o);

// Runs the parsed command `o.command`; returns the exit code (status: 3 while frames are
// not done). Throws InputError for bad input, Interrupted on SIGINT/SIGTERM, anything
// else on failure.
int run_command(CommandLineOptions& o);

}  // namespace facefarm
