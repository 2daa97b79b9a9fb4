#include "anim/core/host_name.h"

#include <unistd.h>

namespace facefarm {

std::string this_host() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0 || name[0] == 0) return "unknown-host";
  std::string host(name);
  return host.substr(0, host.find('.'));
}

}  // namespace facefarm
