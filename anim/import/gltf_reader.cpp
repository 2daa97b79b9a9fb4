// glTF 2.0 import (read_gltf in mesh_io.h): every triangle primitive of the default
// scene with node transforms applied, vertices welded at UV seams, and the meshes' morph
// targets (blendshapes) carried as per-vertex position deltas.
#include <algorithm>
#include <array>
#include <cstring>
#include <functional>
#include <map>
#include <numeric>
#include <optional>
#include <unordered_map>

#include "anim/import/mesh_io.h"

#include <cmath>
#include <fmt/format.h>

// The one translation unit with tinygltf's implementation. Images are never needed
// (only geometry is imported), so stb is left out: Debian ships no stb headers.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

namespace facefarm::anim {

namespace {

[[noreturn]] void fail_at(const std::filesystem::path& file, int line, const std::string& field,
                          const std::string& what) {
  throw InputError({file.string(), line, 0}, field, what);
}

}  // namespace
// ---------------------------------------------------------------------------------------
// glTF

namespace {

// Column-major 4x4 of a node (matrix, or TRS).
std::array<double, 16> node_matrix(const tinygltf::Node& n) {
  std::array<double, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  if (n.matrix.size() == 16) {
    std::copy(n.matrix.begin(), n.matrix.end(), m.begin());
    return m;
  }
  double qx = 0, qy = 0, qz = 0, qw = 1;
  if (n.rotation.size() == 4) qx = n.rotation[0], qy = n.rotation[1], qz = n.rotation[2], qw = n.rotation[3];
  const double s[3] = {n.scale.size() == 3 ? n.scale[0] : 1, n.scale.size() == 3 ? n.scale[1] : 1,
                       n.scale.size() == 3 ? n.scale[2] : 1};
  const double r[9] = {1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy + qz * qw), 2 * (qx * qz - qy * qw),
                       2 * (qx * qy - qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz + qx * qw),
                       2 * (qx * qz + qy * qw), 2 * (qy * qz - qx * qw), 1 - 2 * (qx * qx + qy * qy)};
  for (int c = 0; c < 3; ++c)
    for (int rr = 0; rr < 3; ++rr) m[c * 4 + rr] = r[c * 3 + rr] * s[c];
  if (n.translation.size() == 3) m[12] = n.translation[0], m[13] = n.translation[1], m[14] = n.translation[2];
  return m;
}

std::array<double, 16> mat_mul(const std::array<double, 16>& a, const std::array<double, 16>& b) {
  std::array<double, 16> o{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) o[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
  return o;
}

// Reads accessor element i as up to 4 doubles (float or normalised integer components).
struct AccessorView {
  const tinygltf::Model* model;
  const tinygltf::Accessor* acc;
  const unsigned char* base = nullptr;
  std::size_t stride = 0;
  int components = 0;

  // Every index and byte extent is checked before anything is read: the accessor, its
  // buffer view and the buffer exist, the view lies inside the buffer and the accessor's
  // elements inside the view. Sizes come from the file, so the arithmetic avoids wrapping.
  AccessorView(const tinygltf::Model& m, int index, const std::filesystem::path& file,
               const std::string& what)
      : model(&m) {
    if (index < 0 || index >= static_cast<int>(m.accessors.size()))
      fail_at(file, 0, what, "accessor index out of range");
    acc = &m.accessors[index];
    const std::string where = what + ": accessor " + std::to_string(index);
    if (acc->bufferView < 0 || acc->bufferView >= static_cast<int>(m.bufferViews.size()))
      fail_at(file, 0, what, "accessor without a buffer view (sparse accessors are not supported)");
    const auto& bv = m.bufferViews[acc->bufferView];
    const std::string view = "buffer view " + std::to_string(acc->bufferView);
    if (bv.buffer < 0 || bv.buffer >= static_cast<int>(m.buffers.size()))
      fail_at(file, 0, where, fmt::format("{} names buffer {}; the file has {} buffer(s)", view, bv.buffer, m.buffers.size()));
    const auto& buf = m.buffers[bv.buffer];
    if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
      fail_at(file, 0, where, fmt::format("{} ({} bytes from offset {}) lies outside buffer {} ({} bytes)", view,
                                          bv.byteLength, bv.byteOffset, bv.buffer, buf.data.size()));
    components = tinygltf::GetNumComponentsInType(acc->type);
    const int csize = tinygltf::GetComponentSizeInBytes(acc->componentType);
    if (components <= 0 || csize <= 0) fail_at(file, 0, where, "unknown element type or component type");
    const std::size_t element = static_cast<std::size_t>(components) * csize;
    const int byte_stride = acc->ByteStride(bv);
    stride = byte_stride > 0 ? static_cast<std::size_t>(byte_stride) : element;
    if (stride < element)
      fail_at(file, 0, where, fmt::format("byte stride {} is smaller than an element ({} bytes)", stride, element));
    // count elements need (count - 1) * stride + element bytes after the accessor's offset.
    const bool fits = acc->byteOffset <= bv.byteLength &&
                      (acc->count == 0 || (element <= bv.byteLength - acc->byteOffset &&
                                           acc->count - 1 <= (bv.byteLength - acc->byteOffset - element) / stride));
    if (!fits)
      fail_at(file, 0, where, fmt::format("{} element(s) of {} byte(s) do not fit in {} ({} bytes from offset {})",
                                          acc->count, element, view, bv.byteLength, acc->byteOffset));
    base = buf.data.data() + bv.byteOffset + acc->byteOffset;
  }
  bool is_float() const { return acc->componentType == TINYGLTF_COMPONENT_TYPE_FLOAT; }
  // Components are copied out byte-wise: a view may start at any byte offset.
  template <typename T>
  T load(const unsigned char* p, int c) const {
    T v;
    std::memcpy(&v, p + c * sizeof(T), sizeof(T));
    return v;
  }
  double get(std::size_t i, int c) const {
    const unsigned char* p = base + i * stride;
    switch (acc->componentType) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: return load<float>(p, c);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        const double v = p[c];
        return acc->normalized ? v / 255.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        const double v = load<std::uint16_t>(p, c);
        return acc->normalized ? v / 65535.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return load<std::uint32_t>(p, c);
      default: return 0;
    }
  }
};

}  // namespace

ImportedMesh read_gltf(const std::filesystem::path& file) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  // Geometry only: images are skipped instead of decoded.
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int,
                           const unsigned char*, int, void*) { return true; },
                        nullptr);
  std::string err, warn;
  const std::string ext = file.extension().string();
  const bool ok = (ext == ".glb" || ext == ".GLB") ? loader.LoadBinaryFromFile(&model, &err, &warn, file.string())
                                                    : loader.LoadASCIIFromFile(&model, &err, &warn, file.string());
  if (!ok) fail_at(file, 0, "mesh", "not a readable glTF 2.0 file: " + (err.empty() ? warn : err));

  ImportedMesh m;
  m.file = file;
  std::map<std::string, int> group_ids;
  std::unordered_map<std::string, int> weld;  // exact position bits -> welded vertex
  int file_vertices = 0;

  // Morph target name -> deltas per welded vertex (grown as vertices are welded).
  std::map<std::string, std::vector<Vec3>> targets;
  std::vector<std::string> target_order;
  auto add_primitive = [&](const tinygltf::Primitive& prim, const std::array<double, 16>& xf,
                           const std::string& where, const tinygltf::Mesh& mesh) {
    if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1)
      fail_at(file, 0, where, "only triangle primitives (mode 4) are supported");
    const auto pos_it = prim.attributes.find("POSITION");
    if (pos_it == prim.attributes.end()) fail_at(file, 0, where, "primitive without POSITION");
    const AccessorView pos(model, pos_it->second, file, where + ".POSITION");
    if (pos.components != 3 || !pos.is_float())
      fail_at(file, 0, where + ".POSITION", "expected float VEC3 positions");
    const auto uv_it = prim.attributes.find("TEXCOORD_0");
    std::optional<AccessorView> uv;
    if (uv_it != prim.attributes.end()) {
      uv.emplace(model, uv_it->second, file, where + ".TEXCOORD_0");
      const int ct = uv->acc->componentType;
      const bool normalised_int = uv->acc->normalized && (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                                          ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
      if (uv->components != 2 || !(uv->is_float() || normalised_int))
        fail_at(file, 0, where + ".TEXCOORD_0", "expected VEC2 texture coordinates (float, or normalised unsigned byte/short)");
    }
    const std::size_t n = pos.acc->count;
    if (uv && uv->acc->count != n) fail_at(file, 0, where + ".TEXCOORD_0", "count differs from POSITION");

    // Weld: glTF duplicates vertices at UV seams; the cage must be connected there.
    std::vector<int> local(n);
    const int uv_base = static_cast<int>(m.uvs.size() / 2);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 p{pos.get(i, 0), pos.get(i, 1), pos.get(i, 2)};
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        fail_at(file, 0, where + ".POSITION", fmt::format("vertex {} has a non-finite coordinate (NaN or Inf)", i));
      const Vec3 w{xf[0] * p.x + xf[4] * p.y + xf[8] * p.z + xf[12],
                   xf[1] * p.x + xf[5] * p.y + xf[9] * p.z + xf[13],
                   xf[2] * p.x + xf[6] * p.y + xf[10] * p.z + xf[14]};
      const float f[3] = {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)};
      std::string key(reinterpret_cast<const char*>(f), sizeof f);
      key.append(reinterpret_cast<const char*>(xf.data()), sizeof(double) * 16);
      auto [it, inserted] = weld.emplace(key, static_cast<int>(m.positions.size()));
      if (inserted) m.positions.push_back(w);
      local[i] = it->second;
      m.file_vertex_to_welded.push_back(it->second);
      m.uvs.push_back(uv ? static_cast<float>(uv->get(i, 0)) : 0.f);
      m.uvs.push_back(uv ? static_cast<float>(1.0 - uv->get(i, 1)) : 0.f);  // glTF v points down
    }
    file_vertices += static_cast<int>(n);

    // Morph targets: POSITION deltas, rotated and scaled like the vertices (no translation).
    const tinygltf::Value& names = mesh.extras.Get("targetNames");
    for (std::size_t t = 0; t < prim.targets.size(); ++t) {
      const auto it = prim.targets[t].find("POSITION");
      if (it == prim.targets[t].end()) continue;
      std::string name = "target" + std::to_string(t);
      if (names.IsArray() && t < names.ArrayLen() && names.Get(static_cast<int>(t)).IsString())
        name = names.Get(static_cast<int>(t)).Get<std::string>();
      const std::string twhere = where + ".targets[" + std::to_string(t) + "].POSITION";
      const AccessorView dv(model, it->second, file, twhere);
      if (dv.components != 3 || !dv.is_float() || dv.acc->count != n) fail_at(file, 0, twhere, "expected one float VEC3 delta per vertex");
      auto [slot, fresh] = targets.try_emplace(name);
      if (fresh) target_order.push_back(name);
      slot->second.resize(m.positions.size());
      for (std::size_t i = 0; i < n; ++i) {
        const Vec3 d{dv.get(i, 0), dv.get(i, 1), dv.get(i, 2)};
        slot->second[local[i]] = Vec3{xf[0] * d.x + xf[4] * d.y + xf[8] * d.z,
                                      xf[1] * d.x + xf[5] * d.y + xf[9] * d.z,
                                      xf[2] * d.x + xf[6] * d.y + xf[10] * d.z};
      }
    }

    std::string mat = "default";
    if (prim.material >= 0 && prim.material < static_cast<int>(model.materials.size()))
      mat = model.materials[prim.material].name.empty() ? "material" + std::to_string(prim.material)
                                                        : model.materials[prim.material].name;
    auto g = group_ids.emplace(mat, static_cast<int>(m.group_names.size()));
    if (g.second) {
      m.group_names.push_back(mat);
      m.group_lines.push_back(0);
    }
    std::vector<std::uint32_t> idx;
    if (prim.indices >= 0) {
      const AccessorView iv(model, prim.indices, file, where + ".indices");
      const int ct = iv.acc->componentType;
      if (iv.components != 1 || !(ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                                  ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
        fail_at(file, 0, where + ".indices", "expected SCALAR indices of unsigned byte, short or int");
      for (std::size_t i = 0; i < iv.acc->count; ++i) idx.push_back(static_cast<std::uint32_t>(iv.get(i, 0)));
    } else {
      idx.resize(n);
      std::iota(idx.begin(), idx.end(), 0u);
    }
    if (idx.size() % 3) fail_at(file, 0, where + ".indices", "index count is not a multiple of 3");
    for (std::size_t t = 0; t < idx.size(); t += 3) {
      for (int k = 0; k < 3; ++k)
        if (idx[t + k] >= n)
          fail_at(file, 0, where + ".indices", "index " + std::to_string(idx[t + k]) + " out of range (" +
                                                   std::to_string(n) + " vertices)");
      const int a = local[idx[t]], b = local[idx[t + 1]], c = local[idx[t + 2]];
      if (a == b || b == c || a == c) continue;  // zero-area after welding: no surface
      m.face_sizes.push_back(3);
      for (int k = 0; k < 3; ++k) {
        m.face_indices.push_back(local[idx[t + k]]);
        m.face_uv_indices.push_back(uv_base + static_cast<int>(idx[t + k]));
      }
      m.face_groups.push_back(g.first->second);
    }
  };

  // Walk the default scene's node tree (or every root node when there is no scene).
  // glTF requires a tree: a node index out of range or met twice on one path (a cycle)
  // is bad input, never a crash.
  std::vector<char> on_path(model.nodes.size(), 0);
  std::function<void(int, const std::array<double, 16>&)> visit = [&](int ni, const std::array<double, 16>& parent) {
    if (ni < 0 || ni >= static_cast<int>(model.nodes.size()))
      fail_at(file, 0, "nodes", "node index " + std::to_string(ni) + " out of range (" +
                                    std::to_string(model.nodes.size()) + " nodes)");
    if (on_path[ni]) fail_at(file, 0, "nodes[" + std::to_string(ni) + "]", "the node hierarchy has a cycle");
    on_path[ni] = 1;
    const auto& node = model.nodes[ni];
    const auto xf = mat_mul(parent, node_matrix(node));
    if (node.mesh >= static_cast<int>(model.meshes.size()))
      fail_at(file, 0, "nodes[" + std::to_string(ni) + "].mesh", "mesh index " + std::to_string(node.mesh) + " out of range");
    if (node.mesh >= 0) {
      const auto& mesh = model.meshes[node.mesh];
      for (std::size_t p = 0; p < mesh.primitives.size(); ++p)
        add_primitive(mesh.primitives[p], xf,
                      "meshes[" + std::to_string(node.mesh) + "].primitives[" + std::to_string(p) + "]", mesh);
    }
    for (int c : node.children) visit(c, xf);
    on_path[ni] = 0;
  };
  const std::array<double, 16> identity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  if (!model.scenes.empty()) {
    const int s = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (s >= static_cast<int>(model.scenes.size())) fail_at(file, 0, "scene", "default scene index out of range");
    for (int n : model.scenes[s].nodes) visit(n, identity);
  } else {
    for (std::size_t i = 0; i < model.meshes.size(); ++i)
      for (std::size_t p = 0; p < model.meshes[i].primitives.size(); ++p)
        add_primitive(model.meshes[i].primitives[p], identity,
                      "meshes[" + std::to_string(i) + "].primitives[" + std::to_string(p) + "]", model.meshes[i]);
  }
  if (m.face_sizes.empty()) fail_at(file, 0, "mesh", "the glTF file has no triangles");
  check_face_geometry(m);
  for (const auto& name : target_order) {
    auto& d = targets[name];
    d.resize(m.positions.size());
    m.morph_targets.push_back({name, std::move(d)});
  }
  return m;
}

}  // namespace facefarm::anim
