#pragma once
// Child processes run from an argument vector (posix_spawn, no shell): ffmpeg for
// videos, python3 for plots. Nothing is ever passed through a shell string, so file
// names with spaces or quotes are safe.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace facefarm {

// The absolute path of `program` on PATH (or `program` itself if it has a slash and is
// executable); nullopt when it is not found.
std::optional<std::filesystem::path> find_program(const std::string& program);

// A running child whose stdin is a pipe we write to; stdout and stderr go to a log file
// (so a failure can be quoted) or are inherited.
class PipedProcess {
 public:
  // argv[0] must be an absolute path (see find_program). log: "" = inherit stderr.
  // The child gets a process group of its own, so a ^C at the terminal reaches only
  // facefarm, which then decides what happens to the child (encode: kill, clean up).
  // Throws std::runtime_error if the process cannot be started.
  PipedProcess(const std::vector<std::string>& argv, const std::filesystem::path& log);
  ~PipedProcess();  // closes stdin and reaps the child if finish() was not called
  PipedProcess(const PipedProcess&) = delete;
  PipedProcess& operator=(const PipedProcess&) = delete;

  // Writes all bytes to the child's stdin; false if the child has gone (broken pipe).
  bool write(const void* data, std::size_t bytes);
  // Closes stdin and waits; returns the exit code (128 + signal if killed).
  int finish();
  // Kills the child (SIGKILL) and reaps it: for a job abandoned half-way.
  void kill();

 private:
  int pid_ = -1;
  int stdin_fd_ = -1;
};

// Runs argv to completion with stdin from /dev/null, stdout+stderr to `log` ("" = inherit).
// Returns the exit code (128 + signal if killed); throws if it cannot be started.
int run_process(const std::vector<std::string>& argv, const std::filesystem::path& log = {});

// The Python interpreter for facefarm's scripts: Debian's /usr/bin/python3 (matplotlib comes
// from python3-matplotlib, which another python3 first on PATH — pyenv, a venv — lacks),
// else python3 on PATH; FACEFARM_PYTHON overrides.
std::string python_interpreter();

// The argument vector that runs `script args...` with the interpreter `python` so that the
// script ends when facefarm does: a SIGKILLed farm task must not leave a plot writing into
// its shot afterwards. A short preamble asks the kernel for SIGTERM when the parent dies
// (and checks the parent is still there), and turns SIGTERM into SystemExit, so the
// script's own finally blocks remove its temporaries.
std::vector<std::string> python_script_argv(const std::filesystem::path& python, const std::string& script,
                                            const std::vector<std::string>& args = {});

// The last `max_lines` lines of a text file (for quoting a child's error output).
std::string tail_of_file(const std::filesystem::path& file, int max_lines = 6);

}  // namespace facefarm
