#include "renderer/farm/subprocess.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace facefarm {

std::optional<std::filesystem::path> find_program(const std::string& program) {
  if (program.find('/') != std::string::npos)
    return ::access(program.c_str(), X_OK) == 0 ? std::optional<std::filesystem::path>(program) : std::nullopt;
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (dir.empty()) continue;
    const std::filesystem::path candidate = std::filesystem::path(dir) / program;
    if (::access(candidate.c_str(), X_OK) == 0 && !std::filesystem::is_directory(candidate)) return candidate;
  }
  return std::nullopt;
}

namespace {

// Spawns argv with the given stdin fd (-1 = /dev/null) and output to log (or inherited).
int spawn(const std::vector<std::string>& argv, int stdin_fd, int close_in_child,
          const std::filesystem::path& log, bool own_process_group = false) {
  std::vector<char*> args;
  std::vector<std::string> copy = argv;
  for (auto& a : copy) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (stdin_fd >= 0) posix_spawn_file_actions_adddup2(&fa, stdin_fd, 0);
  else posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  if (close_in_child >= 0) posix_spawn_file_actions_addclose(&fa, close_in_child);
  if (!log.empty()) {
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
  }
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  if (own_process_group) {
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);
  }
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &fa, &attr, args.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  return pid;
}

int wait_exit_code(int pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

PipedProcess::PipedProcess(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  // A write to a child that has exited must report an error, not kill us.
  ::signal(SIGPIPE, SIG_IGN);
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  try {
    pid_ = spawn(argv, fds[0], fds[1], log, /*own_process_group=*/true);
  } catch (...) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw;
  }
  ::close(fds[0]);
  stdin_fd_ = fds[1];
}

PipedProcess::~PipedProcess() {
  if (pid_ > 0) finish();
}

bool PipedProcess::write(const void* data, std::size_t bytes) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(stdin_fd_, p, bytes);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return true;
}

int PipedProcess::finish() {
  if (stdin_fd_ >= 0) ::close(stdin_fd_);
  stdin_fd_ = -1;
  const int code = pid_ > 0 ? wait_exit_code(pid_) : -1;
  pid_ = -1;
  return code;
}

void PipedProcess::kill() {
  if (pid_ > 0) ::kill(pid_, SIGKILL);
  finish();
}

int run_process(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  return wait_exit_code(spawn(argv, -1, -1, log));
}

std::string python_interpreter() {
  if (const char* env = std::getenv("FACEFARM_PYTHON")) return env;
  return std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

std::vector<std::string> python_script_argv(const std::filesystem::path& python, const std::string& script,
                                            const std::vector<std::string>& args) {
  // prctl(PR_SET_PDEATHSIG = 1, SIGTERM); argv[1] is our pid, to catch a parent that died
  // before the request; runpy then runs the script as __main__ with its own argv.
  static const char* const kPreamble =
      "import ctypes, os, runpy, signal, sys\n"
      "signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))\n"
      "ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM, 0, 0, 0)\n"
      "if os.getppid() != int(sys.argv[1]):\n"
      "    sys.exit(143)\n"
      "sys.argv = sys.argv[2:]\n"
      "runpy.run_path(sys.argv[0], run_name='__main__')\n";
  std::vector<std::string> argv = {python.string(), "-c", kPreamble, std::to_string(::getpid()), script};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

std::string tail_of_file(const std::filesystem::path& file, int max_lines) {
  std::ifstream in(file);
  std::deque<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    lines.push_back(line);
    if (static_cast<int>(lines.size()) > max_lines) lines.pop_front();
  }
  std::string out;
  for (const auto& l : lines) out += (out.empty() ? "" : " | ") + l;
  return out;
}

}  // namespace facefarm
