#pragma once
// Frame lists for renders and farm tasks: "1-100", "1-100x2" (every 2nd), "1,5,10-20",
// and contiguous chunks of such a list for --chunk K/N.
#include <string>
#include <vector>

namespace facefarm {

// Parses a frame range into an ascending list of distinct frame numbers (>= 0).
// Throws InputError (field "--frames" or `field`) for malformed text.
std::vector<int> parse_frame_range(const std::string& text, const std::string& field = "--frames");

struct ChunkSpec {
  int index = 1;  // 1-based K
  int count = 1;  // N
};
// Parses "K/N" with 1 <= K <= N.
ChunkSpec parse_chunk(const std::string& text);

// The last frame of a timeline: frames start at 0, frame f is at f / fps, and the last
// one is the latest not after the end (a tolerance keeps it when duration · fps is an
// integer up to rounding). Renders and trajectory exports both use this.
int last_timeline_frame(double duration_s, double fps);

// Chunk K of N: contiguous, sizes differ by at most one, every frame in exactly one chunk.
std::vector<int> frames_of_chunk(const std::vector<int>& frames, ChunkSpec chunk);

}  // namespace facefarm
