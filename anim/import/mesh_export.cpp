#include "anim/import/mesh_export.h"

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "anim/core/atomic_file.h"
#include "anim/rig/face_pipeline.h"

namespace facefarm::anim {

namespace {

// Through a temporary (anim/core/atomic_file.h): a failed export never leaves a half file.
template <class Body>
void write_atomically(const std::filesystem::path& out, Body body) {
  write_file_atomically(out, [&](std::ostream& f) {
    f << "# facefarm mesh export: metres, face frame (+X subject's left, -Y out of the face, +Z up)\n";
    body(f);
  });
}

}  // namespace

void write_obj(const FrameGeometry& geometry, const std::filesystem::path& out) {
  write_atomically(out, [&](std::ostream& f) {
    std::size_t base = 1;
    std::string buf;
    for (const FrameMesh& m : geometry.meshes) {
      buf.clear();
      fmt::format_to(std::back_inserter(buf), "o {}\n", m.name);
      const std::size_t n = m.vertex_count();
      const bool uv = m.uvs.size() == 2 * n, nrm = m.normals.size() == 3 * n;
      for (std::size_t v = 0; v < n; ++v)
        fmt::format_to(std::back_inserter(buf), "v {:.7g} {:.7g} {:.7g}\n", m.positions[3 * v], m.positions[3 * v + 1],
                       m.positions[3 * v + 2]);
      if (uv)
        for (std::size_t v = 0; v < n; ++v)
          fmt::format_to(std::back_inserter(buf), "vt {:.7g} {:.7g}\n", m.uvs[2 * v], m.uvs[2 * v + 1]);
      if (nrm)
        for (std::size_t v = 0; v < n; ++v)
          fmt::format_to(std::back_inserter(buf), "vn {:.6g} {:.6g} {:.6g}\n", m.normals[3 * v], m.normals[3 * v + 1],
                         m.normals[3 * v + 2]);
      int part = -1;
      for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        if (static_cast<int>(m.parts[t]) != part) {
          part = static_cast<int>(m.parts[t]);
          fmt::format_to(std::back_inserter(buf), "usemtl {}\n", surface_part_name(m.parts[t]));
        }
        buf += 'f';
        for (int k = 0; k < 3; ++k) {
          const std::size_t i = base + m.triangles[3 * t + k];
          if (uv && nrm) fmt::format_to(std::back_inserter(buf), " {0}/{0}/{0}", i);
          else if (nrm) fmt::format_to(std::back_inserter(buf), " {0}//{0}", i);
          else fmt::format_to(std::back_inserter(buf), " {}", i);
        }
        buf += '\n';
      }
      base += n;
      f << buf;
    }
  });
}

void write_obj(const std::vector<CageMesh>& cages, const std::filesystem::path& out) {
  write_atomically(out, [&](std::ostream& f) {
    std::size_t vbase = 1, tbase = 1;
    std::string buf;
    for (const CageMesh& c : cages) {
      buf.clear();
      fmt::format_to(std::back_inserter(buf), "o {}\n", c.name);
      // Area-weighted vertex normals of the polygons (fan cross products).
      std::vector<Vec3> normals(c.positions.size());
      std::size_t start = 0;
      for (int size : c.face_sizes) {
        const Vec3& a = c.positions[c.face_indices[start]];
        for (int k = 1; k + 1 < size; ++k) {
          const Vec3 n = cross(c.positions[c.face_indices[start + k]] - a, c.positions[c.face_indices[start + k + 1]] - a);
          for (int j = 0; j < size; ++j) normals[c.face_indices[start + j]] += n;
        }
        start += size;
      }
      for (const Vec3& p : c.positions) fmt::format_to(std::back_inserter(buf), "v {:.7g} {:.7g} {:.7g}\n", p.x, p.y, p.z);
      for (std::size_t i = 0; i + 1 < c.uvs.size(); i += 2)
        fmt::format_to(std::back_inserter(buf), "vt {:.7g} {:.7g}\n", c.uvs[i], c.uvs[i + 1]);
      for (const Vec3& n0 : normals) {
        const Vec3 n = normalize(n0);
        fmt::format_to(std::back_inserter(buf), "vn {:.6g} {:.6g} {:.6g}\n", n.x, n.y, n.z);
      }
      const bool uv = !c.face_uv_indices.empty();
      int part = -1;
      start = 0;
      for (std::size_t fi = 0; fi < c.face_count(); ++fi) {
        if (static_cast<int>(c.face_parts[fi]) != part) {
          part = static_cast<int>(c.face_parts[fi]);
          fmt::format_to(std::back_inserter(buf), "usemtl {}\n", surface_part_name(c.face_parts[fi]));
        }
        buf += 'f';
        for (int k = 0; k < c.face_sizes[fi]; ++k) {
          const std::size_t v = vbase + c.face_indices[start + k];
          if (uv) fmt::format_to(std::back_inserter(buf), " {}/{}/{}", v, tbase + c.face_uv_indices[start + k], v);
          else fmt::format_to(std::back_inserter(buf), " {0}//{0}", v);
        }
        buf += '\n';
        start += c.face_sizes[fi];
      }
      vbase += c.positions.size();
      tbase += c.uvs.size() / 2;
      f << buf;
    }
  });
}

void export_mesh_obj(const FaceSpec& face, const AnimationSpec& animation, double seconds, int level,
                     const std::filesystem::path& out) {
  FaceSpec spec = face;
  if (level > 0) spec.subdivision_level = level;
  if (level == 0) spec.subdivision_level = 0;
  FacePipeline pipeline(spec, animation);
  if (level == 0) {
    write_obj(pipeline.cage_at(seconds), out);
  } else {
    write_obj(pipeline.geometry_at(seconds), out);
  }
}

}  // namespace facefarm::anim
