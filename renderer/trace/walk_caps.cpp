#include "renderer/trace/walk_caps.h"

#include "renderer/core/math.h"
#include "renderer/trace/embree_scene.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <cstring>

namespace facefarm {

namespace {

// The bits of a position (−0 and +0 are one position).
std::array<std::uint32_t, 3> position_bits(std::span<const float> positions, std::uint32_t v) {
  std::array<std::uint32_t, 3> bits;
  for (int k = 0; k < 3; ++k) {
    const float x = positions[3 * std::size_t{v} + k] + 0.0f;
    std::memcpy(&bits[k], &x, sizeof x);
  }
  return bits;
}

// Directed edges a → b (as the triangles run) used by exactly one triangle in either
// direction, by vertex index; a degenerate edge a → a is none.
std::vector<std::pair<std::uint32_t, std::uint32_t>> open_edges(std::size_t vertex_count,
                                                                std::span<const std::uint32_t> triangles) {
  const std::size_t edges = triangles.size();
  std::vector<std::uint32_t> start(vertex_count + 1, 0), target(edges);
  for (std::size_t e = 0; e < edges; ++e) ++start[triangles[e] + 1];
  for (std::size_t v = 0; v < vertex_count; ++v) start[v + 1] += start[v];
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t e = 0; e < edges; ++e) target[fill[triangles[e]]++] = triangles[e - e % 3 + (e + 1) % 3];
  const auto list = [&](std::uint32_t from) {
    return std::span<const std::uint32_t>(target.data() + start[from], start[from + 1] - start[from]);
  };
  std::vector<std::pair<std::uint32_t, std::uint32_t>> open;
  for (std::uint32_t a = 0; a < vertex_count; ++a)
    for (const std::uint32_t b : list(a)) {
      if (b == a || std::find(list(b).begin(), list(b).end(), a) != list(b).end()) continue;  // b → a: shared
      if (std::count(list(a).begin(), list(a).end(), b) == 1) open.emplace_back(a, b);
    }
  return open;
}

}  // namespace

WalkCaps find_walk_caps(std::span<const std::uint32_t> triangles, std::size_t vertex_count,
                        std::span<const float> weld_positions) {
  WalkCaps caps;
  // Open by index first (cheap, one pass); then only those edges' vertices are welded by
  // position, and an edge stays open when no other open edge joins the same two points.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> open = open_edges(vertex_count, triangles);
  if (open.empty()) return caps;
  const std::span<const float> positions = weld_positions.size() == 3 * vertex_count ? weld_positions : std::span<const float>();
  caps.problems.unwelded = positions.empty();
  std::vector<std::uint32_t> ends;
  if (!positions.empty())
    for (const auto& [a, b] : open) ends.insert(ends.end(), {a, b});
  std::sort(ends.begin(), ends.end(), [&](std::uint32_t a, std::uint32_t b) {
    const auto pa = position_bits(positions, a), pb = position_bits(positions, b);
    return pa != pb ? pa < pb : a < b;
  });
  std::vector<std::pair<std::uint32_t, std::uint32_t>> weld;  // (vertex, the lowest vertex at its position)
  for (std::size_t i = 0; i < ends.size(); ++i)
    weld.emplace_back(ends[i], i > 0 && position_bits(positions, ends[i]) == position_bits(positions, ends[i - 1])
                                   ? weld.back().second
                                   : ends[i]);
  std::sort(weld.begin(), weld.end());
  auto welded = [&](std::uint32_t v) {
    const auto it = std::lower_bound(weld.begin(), weld.end(), std::make_pair(v, 0u));
    return it != weld.end() && it->first == v ? it->second : v;
  };
  for (auto& [a, b] : open) {
    a = welded(a);
    b = welded(b);
  }
  std::vector<std::uint64_t> keys;
  for (const auto& [a, b] : open) keys.push_back(std::uint64_t{std::min(a, b)} << 32 | std::max(a, b));
  std::sort(keys.begin(), keys.end());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> boundary;
  for (const auto& [a, b] : open) {
    const std::uint64_t key = std::uint64_t{std::min(a, b)} << 32 | std::max(a, b);
    const auto range = std::equal_range(keys.begin(), keys.end(), key);
    if (a != b && range.second - range.first == 1) boundary.emplace_back(a, b);
  }
  if (boundary.empty()) return caps;
  std::sort(boundary.begin(), boundary.end());
  const auto first_from = [&](std::uint32_t v) {
    return std::lower_bound(boundary.begin(), boundary.end(), std::make_pair(v, 0u));
  };
  // Pinch vertices (more than one boundary edge leaves them) and the triangles round them,
  // by welded corners (their normals give the turn round the vertex).
  std::vector<std::uint32_t> pinches;
  for (std::size_t e = 1; e < boundary.size(); ++e)
    if (boundary[e].first == boundary[e - 1].first && (pinches.empty() || pinches.back() != boundary[e].first))
      pinches.push_back(boundary[e].first);
  caps.problems.pinch_vertices = pinches.size();
  std::vector<std::pair<std::uint32_t, std::array<std::uint32_t, 3>>> fan;  // (pinch vertex, triangle)
  if (!pinches.empty())
    for (std::size_t t = 0; t + 2 < triangles.size(); t += 3) {
      const std::array<std::uint32_t, 3> c{welded(triangles[t]), welded(triangles[t + 1]), welded(triangles[t + 2])};
      for (const std::uint32_t v : c)
        if (std::binary_search(pinches.begin(), pinches.end(), v)) fan.emplace_back(v, c);
    }
  std::sort(fan.begin(), fan.end());
  std::vector<char> used(boundary.size(), 0);

  // From boundary edge u → v (the mesh on its left seen from outside, the hole on its
  // right), the hole's next edge leaves v where a turn about the surface normal at v,
  // from v → u through the hole, first meets an unused boundary edge; boundary.size() if none.
  const auto point = [&](std::uint32_t v) {
    return Vec3f{positions[3 * std::size_t{v}], positions[3 * std::size_t{v} + 1], positions[3 * std::size_t{v} + 2]};
  };
  const auto next_across_hole = [&](std::uint32_t u, std::uint32_t v) {
    const auto begin = std::lower_bound(fan.begin(), fan.end(), v, [](const auto& f, std::uint32_t x) { return f.first < x; });
    Vec3f n{0, 0, 0};
    for (auto t = begin; t != fan.end() && t->first == v; ++t) {
      const Vec3f a = point(t->second[0]);
      n = n + cross(point(t->second[1]) - a, point(t->second[2]) - a);
    }
    const Vec3f back = point(u) - point(v);
    std::size_t best = boundary.size();
    double best_turn = 0;
    for (auto it = first_from(v); it != boundary.end() && it->first == v; ++it) {
      const auto e = static_cast<std::size_t>(it - boundary.begin());
      if (used[e]) continue;
      const Vec3f out = point(it->second) - point(v);
      double turn = std::atan2(double(dot(cross(back, out), n)), double(dot(back, out)));
      if (turn <= 0) turn += 2 * M_PI;
      if (best == boundary.size() || turn < best_turn) best = e, best_turn = turn;
    }
    return best;
  };
  // Chain the boundary edges into loops: from an edge's end, the unused boundary edge that
  // starts there (at a pinch, the one across the same hole).
  for (std::size_t first = 0; first < boundary.size(); ++first) {
    if (used[first]) continue;
    caps.loop_begin.push_back(static_cast<std::uint32_t>(caps.loop_vertices.size()));
    std::size_t e = first;
    for (;;) {
      used[e] = 1;
      caps.loop_vertices.push_back(boundary[e].first);
      const auto [from, next_vertex] = boundary[e];
      std::size_t next = !positions.empty() && std::binary_search(pinches.begin(), pinches.end(), next_vertex)
                             ? next_across_hole(from, next_vertex)
                             : boundary.size();
      for (auto it = first_from(next_vertex); next == boundary.size() && it != boundary.end() && it->first == next_vertex; ++it)
        if (!used[static_cast<std::size_t>(it - boundary.begin())]) next = static_cast<std::size_t>(it - boundary.begin());
      if (next == boundary.size()) {
        if (next_vertex != boundary[first].first) ++caps.problems.open_chains;  // capped across its gap
        break;
      }
      e = next;
    }
  }
  caps.loop_begin.push_back(static_cast<std::uint32_t>(caps.loop_vertices.size()));
  // Fans: edge i → i+1 of a loop runs the way its mesh triangle does, so the cap
  // triangle (i+1, i, centroid) shares the edge the other way round, wound outward.
  for (std::size_t l = 0; l + 1 < caps.loop_begin.size(); ++l) {
    const std::uint32_t b = caps.loop_begin[l], e = caps.loop_begin[l + 1];
    const auto centroid = static_cast<std::uint32_t>(caps.loop_vertices.size() + l);
    if (e - b < 3) {
      ++caps.problems.short_loops;
      continue;
    }
    for (std::uint32_t i = b; i < e; ++i) caps.triangles.insert(caps.triangles.end(), {i + 1 < e ? i + 1 : b, i, centroid});
  }
  if (caps.triangles.empty()) {
    WalkCaps none;
    none.problems = caps.problems;
    return none;
  }
  return caps;
}

std::string WalkCapProblems::describe() const {
  std::string s;
  const auto add = [&](std::size_t n, const char* one, const char* many) {
    if (n > 0) s += (s.empty() ? "" : "; ") + std::to_string(n) + " " + (n == 1 ? one : many);
  };
  if (unwelded) s = "no rest positions to weld by (a deforming mesh needs reference_positions): every normal or UV seam is an opening";
  add(open_chains, "open boundary chain (capped across its gap)", "open boundary chains (capped across their gaps)");
  add(short_loops, "boundary loop of fewer than 3 edges (left open)", "boundary loops of fewer than 3 edges (left open)");
  add(crossing_loops, "cap whose fan from the loop's centroid crosses the mesh (walks crossing it are lost)",
      "caps whose fans from their loops' centroids cross the mesh (walks crossing them are lost)");
  return s;
}

void place_walk_cap_vertices(const WalkCaps& caps, std::span<const float> positions, float* out) {
  const std::size_t loops = caps.loop_count(), ring = caps.loop_vertices.size();
  for (std::size_t i = 0; i < ring; ++i) {
    std::memcpy(out + 4 * i, positions.data() + 3 * std::size_t{caps.loop_vertices[i]}, 3 * sizeof(float));
    out[4 * i + 3] = 0;
  }
  for (std::size_t l = 0; l < loops; ++l) {
    double c[3] = {0, 0, 0};
    const std::uint32_t b = caps.loop_begin[l], e = caps.loop_begin[l + 1];
    for (std::uint32_t i = b; i < e; ++i)
      for (int k = 0; k < 3; ++k) c[k] += out[4 * i + k];
    float* centroid = out + 4 * (ring + l);
    for (int k = 0; k < 3; ++k) centroid[k] = static_cast<float>(c[k] / std::max<std::uint32_t>(1, e - b));
    centroid[3] = 0;
  }
}

std::size_t count_crossing_cap_fans(const WalkCapGeometry& caps, unsigned mesh_geometry,
                                    const std::function<bool(const Ray&, SurfaceHit*)>& intersect) {
  const WalkCaps& c = caps.caps;
  const std::size_t ring = c.loop_vertices.size();
  const auto at = [&](std::size_t i) {
    return Vec3f{caps.vertices[4 * i], caps.vertices[4 * i + 1], caps.vertices[4 * i + 2]};
  };
  std::size_t crossing = 0;
  for (std::size_t l = 0; l < c.loop_count(); ++l) {
    const Vec3f centroid = at(ring + l);
    bool crosses = false;
    for (std::uint32_t i = c.loop_begin[l]; i < c.loop_begin[l + 1] && !crosses; ++i) {
      const Vec3f to = at(i) - centroid;
      const float length = std::sqrt(length_squared(to));
      SurfaceHit hit;
      crosses = length > 0 && intersect(Ray{centroid, to / length, 0.999f * length}, &hit) && hit.geometry == mesh_geometry;
    }
    crossing += crosses;
  }
  return crossing;
}

bool WalkCapGeometry::build(RTCDevice device, RTCScene scene, WalkCaps mesh_caps, std::span<const float> positions,
                            std::span<const float> close_positions, bool deforming_mesh) {
  caps = std::move(mesh_caps);
  if (caps.triangles.empty()) return false;
  deforming = deforming_mesh;
  geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  const std::size_t nv = caps.vertex_count(), nt = caps.triangles.size() / 3;
  vertices = static_cast<float*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 4 * sizeof(float), nv));
  if (!close_positions.empty()) {
    rtcSetGeometryTimeStepCount(geometry, 2);
    vertices_close = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 1, RTC_FORMAT_FLOAT3, 4 * sizeof(float), nv));
  }
  auto* index = static_cast<std::uint32_t*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), nt));
  if (!vertices || !index || (!close_positions.empty() && !vertices_close)) {  // the caller checks errors
    rtcReleaseGeometry(geometry);
    geometry = nullptr;
    return false;
  }
  std::memcpy(index, caps.triangles.data(), caps.triangles.size() * sizeof(std::uint32_t));
  place_walk_cap_vertices(caps, positions, vertices);
  if (vertices_close) place_walk_cap_vertices(caps, close_positions, vertices_close);
  rtcSetGeometryMask(geometry, kWalkCapMask);
  rtcSetGeometryBuildQuality(geometry, deforming ? RTC_BUILD_QUALITY_REFIT : RTC_BUILD_QUALITY_HIGH);
  rtcCommitGeometry(geometry);
  id = rtcAttachGeometry(scene, geometry);
  return true;
}

void WalkCapGeometry::update(std::span<const float> positions, std::span<const float> close_positions) {
  if (!geometry || !deforming) return;
  place_walk_cap_vertices(caps, positions, vertices);
  rtcUpdateGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0);
  if (vertices_close) {
    place_walk_cap_vertices(caps, close_positions, vertices_close);
    rtcUpdateGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 1);
  }
  rtcCommitGeometry(geometry);
}

void WalkCapGeometry::release(RTCScene scene) {
  if (!geometry) return;
  if (id != RTC_INVALID_GEOMETRY_ID) rtcDetachGeometry(scene, id);
  rtcReleaseGeometry(geometry);
  geometry = nullptr;
  id = RTC_INVALID_GEOMETRY_ID;
}

}  // namespace facefarm
