#pragma once
// The name of this host as farm records use it: in frame claims and manifests (which
// worker rendered what) and in the names of temporaries (whose process writes one).
#include <string>

namespace facefarm {

// The short host name (gethostname up to the first '.'), "unknown-host" if it cannot be read.
std::string this_host();

}  // namespace facefarm
