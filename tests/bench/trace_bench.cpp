// Path tracer throughput on the default head scene, next to the practical limit: the
// same number of random incoherent rays shot at the same geometry straight through
// Embree (bare rtcIntersect1 closest-hit queries, one ray at a time as the tracer does,
// no shading, no shadow-ray shortcut), and the tracer's own recorded rays replayed the
// same way (BM_EmbreeTracerRays). Counters: rays/s.
// Run: build/tests/trace_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include "tests/bench/tuned_benchmark_main.h"

#include <algorithm>
#include <atomic>
#include <map>

#include <sys/resource.h>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "anim/rig/face_pipeline.h"
#include "renderer/core/rng.h"
#include "renderer/core/sampling.h"
#include "renderer/scene/scene_parser.h"
#include "renderer/trace/embree_scene.h"
#include "renderer/trace/frame_renderer.h"

namespace facefarm {
namespace {

// The default scene (head, key + fill softboxes, constant environment) at 160×120, 8 spp.
struct HeadScene {
  SceneSpec scene;
  anim::FrameGeometry geometry;
  HeadScene() {
    scene = parse_scene("", "bench.toml", ".", {"render.resolution=[160,120]", "render.spp=8"});
    anim::FacePipeline pipeline(scene.face, scene.animation);
    geometry = pipeline.geometry_at(0.0);
  }
};
HeadScene& head() {
  static HeadScene h;
  return h;
}

// Process CPU time (all threads), seconds: with other jobs on the machine, rays per
// CPU-second shows the per-core cost, which wall time alone would hide.
double process_cpu_seconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Rays one path-traced frame of the head scene traces (camera + bounce + shadow).
std::int64_t rays_per_frame() {
  static const std::int64_t n = [] {
    FrameRenderer r(head().scene);
    r.set_geometry(head().geometry);
    RenderStats stats;
    r.render(0, {}, &stats);
    return static_cast<std::int64_t>(stats.rays);
  }();
  return n;
}

void BM_PathTracer(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  FrameRenderer renderer(head().scene);
  renderer.set_geometry(head().geometry);
  renderer.set_thread_count(threads);
  std::uint64_t rays = 0;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    RenderStats stats;
    benchmark::DoNotOptimize(renderer.render(0, {}, &stats));
    rays += stats.rays;
  }
  state.counters["rays_per_second"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_cpu_second"] = static_cast<double>(rays) / (process_cpu_seconds() - cpu0);
  state.counters["rays_per_frame"] = static_cast<double>(rays) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_PathTracer)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Incoherent rays: origins uniform in the head's bounding box grown by 50 %, directions
// uniform on the sphere, a pure function of the index.
std::vector<Ray> incoherent_rays(const EmbreeScene& scene, std::int64_t count) {
  const Vec3f lo = scene.bounds_min(), hi = scene.bounds_max();
  const Vec3f centre = (lo + hi) * 0.5f, half = (hi - lo) * 0.75f;
  std::vector<Ray> rays(static_cast<std::size_t>(count));
  for (std::int64_t i = 0; i < count; ++i) {
    const std::uint64_t a = hash_values(1, static_cast<std::uint64_t>(i)), b = mix64(a);
    auto u = [](std::uint64_t h, int k) { return u32_to_unit_float(static_cast<std::uint32_t>(h >> (32 * k))); };
    rays[i].origin = centre + Vec3f{(2 * u(a, 0) - 1) * half.x, (2 * u(a, 1) - 1) * half.y, (2 * u(b, 0) - 1) * half.z};
    rays[i].dir = square_to_uniform_sphere({u(b, 1), u(mix64(b), 0)});
    rays[i].tmax = INFINITY;
  }
  return rays;
}

// rays/s, rays per CPU-second and the hit fraction of `count` rays per iteration.
void set_ray_counters(benchmark::State& state, std::int64_t count, double cpu0, std::uint64_t hits) {
  const double rays = static_cast<double>(count) * state.iterations();
  state.counters["rays_per_second"] = benchmark::Counter(rays, benchmark::Counter::kIsRate);
  state.counters["rays_per_cpu_second"] = rays / (process_cpu_seconds() - cpu0);
  state.counters["hit_fraction"] = static_cast<double>(hits) / rays;
}

// The same incoherent rays in packets of N (rtcIntersect4/8/16; Embree's ray streams are
// these packets in Embree 3's API): the better of these and the one-ray loop is the
// practical limit the path tracer is compared with.
template <int N, class RayHitN, class Intersect>
void embree_packets(benchmark::State& state, Intersect intersect) {
  const int threads = static_cast<int>(state.range(0));
  EmbreeScene scene;
  scene.set_geometry(head().geometry, [](const anim::FrameMesh&, anim::SurfacePart) { return 0; });
  const std::int64_t count = rays_per_frame() / N * N;
  const std::vector<Ray> rays = incoherent_rays(scene, count);
  tbb::task_arena arena(threads);
  std::atomic<std::uint64_t> hits{0};
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, count / N, 4096 / N), [&](const auto& r) {
        std::uint64_t h = 0;
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        alignas(64) int valid[N];
        for (int k = 0; k < N; ++k) valid[k] = -1;
        for (std::int64_t p = r.begin(); p != r.end(); ++p) {
          alignas(64) RayHitN rh;
          for (int k = 0; k < N; ++k) {
            const Ray& ray = rays[p * N + k];
            rh.ray.org_x[k] = ray.origin.x; rh.ray.org_y[k] = ray.origin.y; rh.ray.org_z[k] = ray.origin.z;
            rh.ray.dir_x[k] = ray.dir.x; rh.ray.dir_y[k] = ray.dir.y; rh.ray.dir_z[k] = ray.dir.z;
            rh.ray.tnear[k] = 0; rh.ray.tfar[k] = INFINITY; rh.ray.time[k] = 0; rh.ray.mask[k] = ~0u;
            rh.ray.id[k] = 0; rh.ray.flags[k] = 0;
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
          }
          intersect(valid, scene.handle(), &context, &rh);
          for (int k = 0; k < N; ++k) h += rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
        }
        hits += h;
      });
    });
  }
  set_ray_counters(state, count, cpu0, hits.load());
}
void BM_EmbreePacket4(benchmark::State& state) { embree_packets<4, RTCRayHit4>(state, rtcIntersect4); }
void BM_EmbreePacket8(benchmark::State& state) { embree_packets<8, RTCRayHit8>(state, rtcIntersect8); }
void BM_EmbreePacket16(benchmark::State& state) { embree_packets<16, RTCRayHit16>(state, rtcIntersect16); }
BENCHMARK(BM_EmbreePacket4)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EmbreePacket8)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EmbreePacket16)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Incoherent rays one at a time (rtcIntersect1), as many per iteration as one
// path-traced frame traces.
void BM_EmbreeIncoherentRays(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  EmbreeScene scene;
  scene.set_geometry(head().geometry, [](const anim::FrameMesh&, anim::SurfacePart) { return 0; });
  const std::int64_t count = rays_per_frame();
  const std::vector<Ray> rays = incoherent_rays(scene, count);
  tbb::task_arena arena(threads);
  std::atomic<std::uint64_t> hits{0};
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, count, 4096), [&](const auto& r) {
        std::uint64_t h = 0;
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        for (std::int64_t i = r.begin(); i != r.end(); ++i) {
          RTCRayHit rh;
          rh.ray.org_x = rays[i].origin.x; rh.ray.org_y = rays[i].origin.y; rh.ray.org_z = rays[i].origin.z;
          rh.ray.dir_x = rays[i].dir.x; rh.ray.dir_y = rays[i].dir.y; rh.ray.dir_z = rays[i].dir.z;
          rh.ray.tnear = 0; rh.ray.tfar = INFINITY; rh.ray.time = 0; rh.ray.mask = ~0u; rh.ray.id = 0; rh.ray.flags = 0;
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(scene.handle(), &context, &rh);
          h += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
        hits += h;
      });
    });
  }
  set_ray_counters(state, count, cpu0, hits.load());
}
BENCHMARK(BM_EmbreeIncoherentRays)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The tracer's own rays through bare Embree: every query one path-traced frame of the
// head scene issues (camera, bounce and walk closest hits with their tnear/tfar, shadow
// rays as occlusion queries), recorded once and replayed with plain rtcIntersect1 /
// rtcOccluded1: no filter callbacks, no hit resolution, no shading. The same count as
// BM_PathTracer's rays_per_frame, the same geometry and the same ray distribution
// (rays leaving surfaces, short walk segments), unlike the random rays above.
const std::vector<TracedQuery>& tracer_queries() {
  static const std::vector<TracedQuery> log = [] {
    std::vector<TracedQuery> q;
    FrameRenderer r(head().scene);
    r.set_geometry(head().geometry);
    r.set_thread_count(1);
    r.record_queries(&q);
    r.render(0);
    return q;
  }();
  return log;
}

// Replays the recorded queries on `threads` threads, `answer(scene, query)` telling
// whether each hit; counts rays/s, hits and the shadow-ray fraction.
template <class Answer>
void replay_tracer_queries(benchmark::State& state, Answer answer) {
  const int threads = static_cast<int>(state.range(0));
  EmbreeScene scene;
  scene.set_geometry(head().geometry, [](const anim::FrameMesh&, anim::SurfacePart) { return 0; });
  const std::vector<TracedQuery>& queries = tracer_queries();
  const auto count = static_cast<std::int64_t>(queries.size());
  tbb::task_arena arena(threads);
  std::atomic<std::uint64_t> hits{0}, shadow{0};
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state) {
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, count, 4096), [&](const auto& r) {
        std::uint64_t h = 0, s = 0;
        for (std::int64_t i = r.begin(); i != r.end(); ++i) {
          const TracedQuery& q = queries[static_cast<std::size_t>(i)];
          h += answer(scene, q);
          s += q.occlusion;
        }
        hits += h;
        shadow += s;
      });
    });
  }
  set_ray_counters(state, count, cpu0, hits.load());
  state.counters["occlusion_fraction"] = static_cast<double>(shadow.load()) / (static_cast<double>(count) * state.iterations());
}

void BM_EmbreeTracerRays(benchmark::State& state) {
  replay_tracer_queries(state, [](const EmbreeScene& scene, const TracedQuery& q) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray.org_x = q.origin.x; rh.ray.org_y = q.origin.y; rh.ray.org_z = q.origin.z;
    rh.ray.dir_x = q.dir.x; rh.ray.dir_y = q.dir.y; rh.ray.dir_z = q.dir.z;
    rh.ray.tnear = q.tnear; rh.ray.tfar = q.tfar; rh.ray.time = q.time; rh.ray.mask = ~0u;
    rh.ray.id = 0; rh.ray.flags = 0;
    if (q.occlusion) {
      rtcOccluded1(scene.handle(), &context, &rh.ray);
      return rh.ray.tfar < 0;
    }
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene.handle(), &context, &rh);
    return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
  });
}
BENCHMARK(BM_EmbreeTracerRays)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same recorded queries through facefarm's own query API (EmbreeScene::
// intersect_geometry / occluded): Embree with the deterministic nearest-hit filter, the
// walk's `only` geometry and the hit resolution (normals, colours, reference positions),
// but no shading or sampling. Between BM_EmbreeTracerRays and BM_PathTracer: the gap
// from bare Embree to this is the query layer's cost, from this to the tracer shading's.
void BM_SceneTracerRays(benchmark::State& state) {
  replay_tracer_queries(state, [](const EmbreeScene& scene, const TracedQuery& q) {
    if (q.occlusion) return scene.occluded(q.origin, q.dir, q.tfar, q.time);
    SurfaceHit hit;
    return scene.intersect_geometry(Ray{q.origin, q.dir, q.tfar, q.time}, q.only, &hit, q.tnear);
  });
}
BENCHMARK(BM_SceneTracerRays)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The skin walk's segments alone (the recorded queries with an `only` geometry), through
// the whole scene (Arg 0: as the tracer traces them, the other meshes rejected by the
// filter) or through a scene holding just the walked mesh (Arg 1: what a separate
// skin-only Embree scene for the walk would cost). One thread.
void BM_WalkSegments(benchmark::State& state) {
  const bool alone = state.range(0) == 1;
  // The mesh most walks are on (the head; other meshes with a skin material walk too).
  std::map<unsigned, std::size_t> by_mesh;
  for (const TracedQuery& q : tracer_queries())
    if (!q.occlusion && q.only != RTC_INVALID_GEOMETRY_ID) ++by_mesh[q.only];
  if (by_mesh.empty()) {
    state.SkipWithError("the recorded frame has no skin-walk segments");
    return;
  }
  const unsigned walked =
      std::max_element(by_mesh.begin(), by_mesh.end(), [](const auto& a, const auto& b) { return a.second < b.second; })->first;
  std::vector<TracedQuery> walk;
  for (const TracedQuery& q : tracer_queries())
    if (!q.occlusion && q.only == walked) walk.push_back(q);
  anim::FrameGeometry geometry = head().geometry;
  if (alone) {
    // Embree numbers a fresh scene's meshes with triangles 0, 1, ... in order.
    std::vector<anim::FrameMesh> kept;
    unsigned id = 0;
    for (auto& m : geometry.meshes)
      if (m.triangle_count() > 0 && id++ == walked) kept.push_back(std::move(m));
    geometry.meshes = std::move(kept);
    geometry.curves.clear();
  }
  EmbreeScene scene;
  scene.set_geometry(geometry, [](const anim::FrameMesh&, anim::SurfacePart) { return 0; });
  std::uint64_t hits = 0;
  const double cpu0 = process_cpu_seconds();
  for (auto _ : state)
    for (const TracedQuery& q : walk) {
      SurfaceHit hit;
      hits += scene.intersect_geometry(Ray{q.origin, q.dir, q.tfar, q.time}, alone ? 0u : q.only, &hit, q.tnear);
    }
  set_ray_counters(state, static_cast<std::int64_t>(walk.size()), cpu0, hits);
  state.counters["walked_meshes"] = static_cast<double>(by_mesh.size());
}
BENCHMARK(BM_WalkSegments)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A dense UV sphere (2·nu·nv triangles) standing in for a finely subdivided head.
anim::FrameGeometry dense_sphere(int nu, int nv) {
  anim::FrameMesh m;
  m.name = "dense";
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const double th = M_PI * j / nv, ph = 2 * M_PI * i / nu;
      const float x = float(std::sin(th) * std::cos(ph)), y = float(std::sin(th) * std::sin(ph)), z = float(std::cos(th));
      m.positions.insert(m.positions.end(), {0.08f * x, 0.1f * y, 0.11f * z});
      m.normals.insert(m.normals.end(), {x, y, z});
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const std::uint32_t a = j * (nu + 1) + i, b = a + 1, c = a + nu + 1, d = c + 1;
      m.triangles.insert(m.triangles.end(), {a, c, b, b, c, d});
      m.parts.insert(m.parts.end(), {anim::SurfacePart::Skin, anim::SurfacePart::Skin});
    }
  anim::FrameGeometry g;
  g.meshes.push_back(std::move(m));
  return g;
}

// Per-frame geometry update: refit (same topology, vertices moved) against a full
// rebuild (topology changed every iteration), for the head and a 200k-triangle mesh.
void BM_SetGeometry(benchmark::State& state) {
  const bool refit = state.range(0) == 1;
  FrameRenderer renderer(head().scene);
  const anim::FrameGeometry source = state.range(1) ? dense_sphere(400, 250) : head().geometry;
  anim::FrameGeometry a = source, b = source;
  if (!refit) {
    b.meshes[0].triangles.resize(b.meshes[0].triangles.size() - 3);
    b.meshes[0].parts.pop_back();
  } else {
    for (std::size_t i = 2; i < b.meshes[0].positions.size(); i += 3) b.meshes[0].positions[i] += 1e-3f;
  }
  renderer.set_geometry(a);
  bool flip = false;
  for (auto _ : state) {
    renderer.set_geometry(flip ? a : b);
    flip = !flip;
  }
  state.SetLabel(std::string(refit ? "refit" : "rebuild") + ", " +
                 std::to_string(source.meshes[0].triangle_count()) + " triangles");
}
BENCHMARK(BM_SetGeometry)->Args({1, 0})->Args({0, 0})->Args({1, 1})->Args({0, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// Control: an embarrassingly parallel integer loop (no memory traffic, no sharing) split
// over the same TBB arena. Its 2-vs-1 thread speedup is what the machine can give at the
// moment of measurement (other jobs on the 2 cores lower it); the tracer's speedup is to
// be read against it.
void BM_ParallelControl(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  tbb::task_arena arena(threads);
  std::atomic<std::uint64_t> sink{0};
  for (auto _ : state) {
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, 64, 1), [&](const auto& r) {
        std::uint64_t x = 0;
        for (int k = r.begin(); k != r.end(); ++k)
          for (std::uint64_t i = 0; i < 400000; ++i) x = mix64(x + i);
        sink += x;
      });
    });
  }
  benchmark::DoNotOptimize(sink.load());
}
BENCHMARK(BM_ParallelControl)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace facefarm

FACEFARM_TUNED_BENCHMARK_MAIN()
