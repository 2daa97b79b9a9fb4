#pragma once
// `facefarm submit (render|batch|sweep) SCENE --slurm …`: a Slurm job array whose task
// i renders chunk i+1 of N (`--chunk $((SLURM_ARRAY_TASK_ID+1))/N`; resume and frame
// claims make requeued or overlapping tasks safe), and a finishing job that runs only
// after every task succeeded (`--dependency=afterok:<array id>`): the same command with
// `--finish-only` (the shot's or the job's videos, plots, contact sheet and report). The scripts are written
// into <job folder>/slurm/ and submitted with sbatch (found on PATH).
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace facefarm {

struct SlurmSubmission {
  std::string command;                 // "render" | "batch" | "sweep"
  std::string scene;                   // the scene file as given
  std::vector<std::string> pass_through;  // the command's own arguments, as given
  int chunks = 1;                      // array tasks
  std::string partition;               // "" = the cluster's default
  std::string time_limit;              // "" = the partition's default; Slurm syntax (e.g. 2:00:00)
  int cpus_per_task = 0;               // 0 = Slurm's default; else also --threads for the tasks
  bool dry_run = false;
  std::filesystem::path job_dir;       // where the scripts go (<job_dir>/slurm/) and what is finished
  std::filesystem::path facefarm;      // absolute path of the facefarm executable the tasks run
  std::filesystem::path working_dir;   // the tasks' working folder (relative paths resolve there)
};

struct SlurmScripts {
  std::filesystem::path array_file, finish_file;
  std::string array_script, finish_script;
};

// Fills in what follows from the scene and the command line: pass_through from `submit_args`
// (everything after "submit"), job_dir (absolute), this executable and the working folder.
void complete_submission(SlurmSubmission& s, const std::filesystem::path& job_dir,
                         const std::vector<std::string>& submit_args);

// Throws InputError for bad --chunks / --partition / --time values.
SlurmScripts make_slurm_scripts(const SlurmSubmission& s);

// Quotes one word for bash (single quotes unless it is plainly safe).
std::string shell_quote(const std::string& word);

// Writes the scripts and submits them (or, with dry_run, prints them and the sbatch
// command lines and writes nothing). Prints the job ids and where the logs go.
// Throws std::runtime_error when sbatch is missing or fails.
void submit_to_slurm(const SlurmSubmission& s, std::ostream& out);

// The arguments of `submit` that are not submit's own (--slurm, --chunks, --partition,
// --time, --cpus-per-task, --dry-run, the command and the scene): what the tasks get.
// args: everything after "submit" on the command line.
std::vector<std::string> submit_pass_through(const std::vector<std::string>& args, const std::string& command,
                                             const std::string& scene);

}  // namespace facefarm
