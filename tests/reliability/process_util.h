#pragma once
// Runs the facefarm binary as a child process for the reliability tests: captured
// stdout/stderr, exit code (128 + signal when killed), optional RLIMIT_FSIZE with
// SIGXFSZ ignored (so an oversized write fails with EFBIG instead of killing).
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <OpenImageIO/imageio.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace facefarm::reliability {

namespace fs = std::filesystem;

struct ProcessResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct SpawnOptions {
  long file_size_limit_bytes = -1;  // RLIMIT_FSIZE; -1 = unchanged
  fs::path cwd;                     // empty = inherit
};

// Starts `facefarm args...` with stdout/stderr into files in `scratch`.
inline pid_t spawn_facefarm(const fs::path& scratch, std::vector<std::string> args, const SpawnOptions& o = {}) {
  args.insert(args.begin(), FACEFARM_BINARY);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string out = (scratch / "stdout").string(), err = (scratch / "stderr").string();
  const pid_t pid = fork();
  if (pid == 0) {
    const int fo = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fo, 1);
    dup2(fe, 2);
    if (!o.cwd.empty() && chdir(o.cwd.c_str()) != 0) _exit(126);
    if (o.file_size_limit_bytes >= 0) {
      signal(SIGXFSZ, SIG_IGN);  // inherited across exec: writes fail with EFBIG
      rlimit lim{static_cast<rlim_t>(o.file_size_limit_bytes), static_cast<rlim_t>(o.file_size_limit_bytes)};
      setrlimit(RLIMIT_FSIZE, &lim);
    }
    execv(FACEFARM_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

inline ProcessResult wait_facefarm(const fs::path& scratch, pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  ProcessResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(scratch / "stdout");
  r.err = slurp(scratch / "stderr");
  return r;
}

inline ProcessResult run_facefarm(const fs::path& scratch, std::vector<std::string> args, const SpawnOptions& o = {}) {
  return wait_facefarm(scratch, spawn_facefarm(scratch, std::move(args), o));
}

// A per-test, per-process scratch folder (ctest -j runs never share one).
inline fs::path scratch_dir(const std::string& suite) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = suite + "_" + info->name();
  for (char& c : name)
    if (c == '/') c = '_';
  const fs::path d = fs::temp_directory_path() / ("facefarm_rel_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A finished frame: OpenImageIO reads every pixel of it.
inline bool frame_is_complete(const fs::path& p) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) return false;
  std::vector<float> px(static_cast<std::size_t>(in->spec().image_pixels()) * in->spec().nchannels);
  return in->read_image(0, 0, 0, -1, OIIO::TypeDesc::FLOAT, px.data());
}

// Every channel of every pixel, as stored (half floats widened exactly); empty if unreadable.
inline std::vector<float> exr_pixels(const fs::path& p) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) return {};
  std::vector<float> px(static_cast<std::size_t>(in->spec().image_pixels()) * in->spec().nchannels);
  if (!in->read_image(0, 0, 0, -1, OIIO::TypeDesc::FLOAT, px.data())) return {};
  return px;
}

// Names in `dir` (recursively) that are neither finished frames nor known side files:
// temporaries, probes, anything a crash could leave.
inline std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string n = e.path().filename().string();
    if (n == ".facefarm.lock") continue;  // the shot's manifest lock: empty, kept on purpose
    if (n.front() == '.' || n.find(".tmp") != std::string::npos) out.push_back(e.path().string());
  }
  return out;
}

// The last line of a process's output, without its newline.
inline std::string last_line(const std::string& s) {
  const std::size_t end = s.size() && s.back() == '\n' ? s.size() - 1 : s.size();
  const std::size_t b = s.rfind('\n', end ? end - 1 : 0);
  return s.substr(b == std::string::npos ? 0 : b + 1, end - (b == std::string::npos ? 0 : b + 1));
}

inline std::string frame_name(int f) {
  char name[32];
  std::snprintf(name, sizeof name, "frame.%04d.exr", f);
  return name;
}

}  // namespace facefarm::reliability
