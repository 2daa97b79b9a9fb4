#include "renderer/farm/slurm.h"

#include <algorithm>
#include <regex>
#include <stdexcept>

#include <fstream>

#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "anim/core/input_error.h"
#include "renderer/farm/subprocess.h"
#include "anim/core/atomic_file.h"

namespace facefarm {

namespace fs = std::filesystem;

std::string shell_quote(const std::string& word) {
  static const std::regex plain(R"(^[A-Za-z0-9_./:=,+@%^-]+$)");
  if (!word.empty() && std::regex_match(word, plain)) return word;
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

namespace {

std::string quoted_words(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : " ") + shell_quote(w);
  return s;
}

bool has_option(const std::vector<std::string>& args, const std::string& name) {
  return std::any_of(args.begin(), args.end(),
                     [&](const std::string& a) { return a == name || a.rfind(name + "=", 0) == 0; });
}

// The #SBATCH header both scripts share.
std::string sbatch_header(const SlurmSubmission& s, const std::string& job_name, const std::string& log) {
  std::string h = "#!/bin/bash\n";
  h += "#SBATCH --job-name=" + job_name + "\n";
  h += "#SBATCH --output=" + log + "\n";
  h += "#SBATCH --chdir=" + s.working_dir.string() + "\n";
  if (!s.partition.empty()) h += "#SBATCH --partition=" + s.partition + "\n";
  if (!s.time_limit.empty()) h += "#SBATCH --time=" + s.time_limit + "\n";
  if (s.cpus_per_task > 0) h += fmt::format("#SBATCH --cpus-per-task={}\n", s.cpus_per_task);
  return h;
}

void validate(const SlurmSubmission& s) {
  if (s.command != "render" && s.command != "batch" && s.command != "sweep")
    throw InputError({}, "submit", "expected render, batch or sweep, got \"" + s.command + "\"");
  if (s.chunks < 1 || s.chunks > 100000)
    throw InputError({}, "--chunks", fmt::format("expected 1-100000 array tasks, got {}", s.chunks));
  static const std::regex time_re(R"(^([0-9]+-)?[0-9]+(:[0-9]+){0,2}$|^UNLIMITED$|^INFINITE$)");
  if (!s.time_limit.empty() && !std::regex_match(s.time_limit, time_re))
    throw InputError({}, "--time", "expected a Slurm time limit (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM:SS), got \"" +
                                       s.time_limit + "\"");
  static const std::regex name_re(R"(^[A-Za-z0-9_.,-]+$)");
  if (!s.partition.empty() && !std::regex_match(s.partition, name_re))
    throw InputError({}, "--partition", "expected a partition name (letters, digits, _ . , -), got \"" + s.partition + "\"");
  if (s.cpus_per_task < 0 || s.cpus_per_task > 1024)
    throw InputError({}, "--cpus-per-task", fmt::format("expected 1-1024, got {}", s.cpus_per_task));
  if (has_option(s.pass_through, "--chunk"))
    throw InputError({}, "--chunk", "set per array task by submit; use --chunks N");
}

// "1234" or "1234;cluster" (sbatch --parsable) -> "1234".
std::string parse_job_id(const std::string& output) {
  static const std::regex id_re(R"((^|\n)([0-9]+)(;[^\n]*)?\s*$)");
  std::smatch m;
  if (!std::regex_search(output, m, id_re)) throw std::runtime_error("sbatch printed no job id: " + output);
  return m[2];
}

// Runs sbatch (argv[0] absolute) with its output in a log beside the scripts; the job id.
std::string submit(std::vector<std::string> argv, const fs::path& log) {
  const int rc = run_process(argv, log);
  std::ifstream in(log);
  std::string output((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::error_code ec;
  fs::remove(log, ec);
  argv[0] = "sbatch";  // as the user would type it, in messages
  while (!output.empty() && (output.back() == '\n' || output.back() == ' ')) output.pop_back();
  if (rc != 0) throw std::runtime_error(fmt::format("{} failed (exit {}): {}", quoted_words(argv), rc, output));
  return parse_job_id(output);
}

}  // namespace

SlurmScripts make_slurm_scripts(const SlurmSubmission& s) {
  validate(s);
  const fs::path dir = s.job_dir / "slurm";
  const std::string name = "facefarm-" + s.job_dir.filename().string();
  SlurmScripts out;
  out.array_file = dir / (s.command + ".sbatch");
  out.finish_file = dir / (s.command + "-finish.sbatch");

  // The tasks: chunk i+1 of N each; rendering only (batch/sweep finish in the last job).
  std::vector<std::string> task = {s.facefarm.string(), s.command, s.scene};
  task.insert(task.end(), s.pass_through.begin(), s.pass_through.end());
  if (s.command != "render") task.push_back("--no-finish");
  std::string task_line = quoted_words(task);
  // The cores Slurm gave the task, not every core of the node.
  if (s.cpus_per_task > 0 && !has_option(s.pass_through, "--threads"))
    task_line += " --threads \"${SLURM_CPUS_PER_TASK}\"";
  task_line += fmt::format(" --chunk \"$((SLURM_ARRAY_TASK_ID+1))/{}\"", s.chunks);

  out.array_script = sbatch_header(s, name, (dir / (s.command + "-%A_%a.log")).string());
  out.array_script += fmt::format("#SBATCH --array=0-{}\n", s.chunks - 1);
  out.array_script += "#SBATCH --requeue\n";
  out.array_script += fmt::format(
      "# facefarm submit: task i renders chunk i+1 of {} of the frames; resume and frame\n"
      "# claims make a requeued or repeated task safe (finished frames are skipped).\n"
      "set -euo pipefail\n"
      "exec {}\n",
      s.chunks, task_line);

  // The finishing job: the shot's video, plots and report, or the job's videos, sheets,
  // plots and report, from the frames the tasks left on disk.
  std::vector<std::string> finish = {s.facefarm.string(), s.command, s.scene};
  finish.insert(finish.end(), s.pass_through.begin(), s.pass_through.end());
  finish.push_back("--finish-only");
  out.finish_script = sbatch_header(s, name + "-finish", (dir / (s.command + "-finish-%j.log")).string());
  out.finish_script += fmt::format(
      "# facefarm submit: runs after every array task succeeded (--dependency=afterok).\n"
      "set -euo pipefail\n"
      "exec {}\n",
      quoted_words(finish));
  return out;
}

void submit_to_slurm(const SlurmSubmission& s, std::ostream& out) {
  const SlurmScripts scripts = make_slurm_scripts(s);
  const std::vector<std::string> array_cmd = {"sbatch", "--parsable", scripts.array_file.string()};
  auto finish_cmd = [&](const std::string& id) {
    return std::vector<std::string>{"sbatch", "--parsable", "--dependency=afterok:" + id, scripts.finish_file.string()};
  };
  if (s.dry_run) {
    fmt::print(out, "# {}\n{}\n# {}\n{}\n", scripts.array_file.string(), scripts.array_script,
               scripts.finish_file.string(), scripts.finish_script);
    fmt::print(out, "# not submitted (--dry-run); the commands would be:\n{}\n{}\n", quoted_words(array_cmd),
               quoted_words(finish_cmd("<array job id>")));
    return;
  }
  const auto sbatch = find_program("sbatch");
  if (!sbatch)
    throw std::runtime_error("sbatch not found on PATH: submit from a Slurm login node, or install Slurm's "
                             "client (Debian package slurm-client); --dry-run prints the scripts without it");
  for (const auto& [file, text] : {std::pair{scripts.array_file, scripts.array_script},
                                   std::pair{scripts.finish_file, scripts.finish_script}}) {
    fs::create_directories(file.parent_path());
    write_bytes_atomically(file, text.data(), text.size());
  }
  for (const auto& f : {scripts.array_file, scripts.finish_file}) ::chmod(f.c_str(), 0755);
  const fs::path log = scripts.array_file.parent_path() / (".sbatch.out-" + std::to_string(::getpid()));
  auto with_path = [&](std::vector<std::string> argv) {
    argv[0] = sbatch->string();
    return argv;
  };
  const std::string array_id = submit(with_path(array_cmd), log);
  const std::string finish_id = submit(with_path(finish_cmd(array_id)), log);
  fmt::print(out, "submitted array job {} ({} task(s)) and finishing job {} (after all succeed)\n", array_id,
             s.chunks, finish_id);
  fmt::print(out, "scripts and logs: {}\nprogress: facefarm status {}\n", (s.job_dir / "slurm").string(),
             s.job_dir.string());
}

void complete_submission(SlurmSubmission& s, const fs::path& job_dir, const std::vector<std::string>& submit_args) {
  s.pass_through = submit_pass_through(submit_args, s.command, s.scene);
  s.job_dir = fs::absolute(job_dir).lexically_normal();
  s.facefarm = fs::canonical("/proc/self/exe");
  s.working_dir = fs::current_path();
}

std::vector<std::string> submit_pass_through(const std::vector<std::string>& args, const std::string& command,
                                             const std::string& scene) {
  // submit's own options; those with a value take the next word unless written --opt=value.
  static const std::vector<std::pair<std::string, bool>> own = {
      {"--slurm", false}, {"--dry-run", false}, {"--chunks", true},
      {"--partition", true}, {"--time", true}, {"--cpus-per-task", true}};
  std::vector<std::string> rest;
  bool command_seen = false, scene_seen = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const auto match = std::find_if(own.begin(), own.end(), [&](const auto& o) {
      return a == o.first || (o.second && a.rfind(o.first + "=", 0) == 0);
    });
    if (match != own.end()) {
      if (match->second && a == match->first) ++i;  // skip its value
      continue;
    }
    if (!command_seen && a == command) {
      command_seen = true;
      continue;
    }
    if (command_seen && !scene_seen && a == scene) {
      scene_seen = true;
      continue;
    }
    rest.push_back(a);
  }
  return rest;
}

}  // namespace facefarm
