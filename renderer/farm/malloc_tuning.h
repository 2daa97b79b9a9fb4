#pragma once
// glibc's allocator tuned for facefarm's few large buffers (subdivision tables, BVH,
// images): transparent huge pages for the heap (glibc.malloc.hugetlb=1) and no returning
// of memory between frames. On this 2-core VM first-touch page faults were a third of a
// render process's setup: whole process, ICT head, 8×8 frame, 5 alternating runs,
// 1.79 s → 1.21 s CPU (docs/benchmarks.md row 2). Glibc reads these tunables only at
// process start, so the process re-executes itself once with them set.
namespace facefarm {

// Call first in main(). Unless GLIBC_TUNABLES already names glibc.malloc.hugetlb (set it
// to 0 to opt out) or FACEFARM_MALLOC_TUNING=off, re-executes /proc/self/exe with the
// same arguments and the tunables appended; returns only when no re-execution happened
// (already tuned, opted out, or exec failed — the process then runs untuned).
void reexec_with_malloc_tuning(char** argv);

}  // namespace facefarm
