#include "renderer/farm/worker_identity.h"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace facefarm {

std::uint64_t process_start_ticks(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // "pid (comm) state ..." where comm may hold spaces and parentheses: skip past the last ')'.
  const auto close = text.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream fields(text.substr(close + 1));
  std::string field;
  // After ')': field 3 (state) is the first; starttime is field 22.
  for (int i = 3; i < 22 && fields >> field; ++i) {}
  std::uint64_t ticks = 0;
  fields >> ticks;
  return ticks;
}

bool local_process_alive(pid_t pid, std::uint64_t start_ticks) {
  if (pid <= 0) return false;
  if (::kill(pid, 0) != 0 && errno != EPERM) return false;
  return start_ticks == 0 || process_start_ticks(pid) == start_ticks;
}

double process_age_seconds() {
  std::ifstream in("/proc/uptime");
  double uptime = 0;
  const std::uint64_t ticks = process_start_ticks(::getpid());
  if (!(in >> uptime) || ticks == 0) return 0;
  return std::max(0.0, uptime - double(ticks) / double(::sysconf(_SC_CLK_TCK)));
}

std::string utc_timestamp(std::time_t t) {
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

std::string utc_now() { return utc_timestamp(std::time(nullptr)); }

}  // namespace facefarm
