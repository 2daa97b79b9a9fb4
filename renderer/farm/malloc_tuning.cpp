#include "renderer/farm/malloc_tuning.h"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace facefarm {

void reexec_with_malloc_tuning(char** argv) {
  const char* opt_out = std::getenv("FACEFARM_MALLOC_TUNING");
  if (opt_out && std::strcmp(opt_out, "off") == 0) return;
  const char* current = std::getenv("GLIBC_TUNABLES");
  const std::string tunables = current ? current : "";
  if (tunables.find("glibc.malloc.hugetlb") != std::string::npos) return;
  // Huge pages for the heap; frames reuse their buffers instead of unmapping and
  // faulting them in again (mmap and trim thresholds above any one frame's buffers).
  const std::string ours =
      "glibc.malloc.hugetlb=1:glibc.malloc.mmap_threshold=268435456:glibc.malloc.trim_threshold=1073741824";
  const std::string value = tunables.empty() ? ours : tunables + ":" + ours;
  if (::setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  ::execv("/proc/self/exe", argv);
  // exec failed (no /proc): run as we are; the marker stays set so no retry happens.
}

}  // namespace facefarm
