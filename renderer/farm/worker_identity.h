#pragma once
// Who is rendering: this host and process, as recorded in manifests and frame claims,
// and whether a recorded local process is still the one that wrote the record.
#include <cstdint>
#include <ctime>
#include <string>

#include <sys/types.h>

#include "anim/core/host_name.h"  // this_host

namespace facefarm {

// Start time of process `pid` in clock ticks since boot (/proc/<pid>/stat field 22);
// 0 when the process does not exist. Together with the pid it names one process even
// after the pid is reused.
std::uint64_t process_start_ticks(pid_t pid);

// True when `pid` runs on this host and, if start_ticks != 0, is the same process that
// had that start time (a reused pid is a different, unrelated process).
bool local_process_alive(pid_t pid, std::uint64_t start_ticks);

// Seconds since this process started (loading, parsing and setup included), from
// /proc; 0 if it cannot be read.
double process_age_seconds();

// Seconds since the epoch as ISO 8601 UTC: "2026-12-15T04:10:00Z".
std::string utc_timestamp(std::time_t t);
std::string utc_now();

}  // namespace facefarm
