// bench_tracking: compute time of the instrument tracking pipeline (detect::Detector) on
// synthetic 160×160×176 u8 volumes (sim_us, noise 1, depth along z, poses of the accuracy grid)
// against a pass that only reads the volume (sum of all voxels), measured in the same run.
//   BM_SumVoxels      sum of every byte of a volume (the memory-bound floor)
//   BM_Track          Detector::detect, robust shaft method, the volumes in turn
//   BM_TrackPaperSvd  the same with the paper's threshold + SVD shaft line
// Then an interleaved run (sum, detect, sum, detect, ...) with medians, the ratio detect / sum
// and the per-stage medians (StageTimes), against the target median ≤ 4 ms and ratio ≤ 4×, and
// an allocation check: allocator calls during 50 detect() calls after a warm-up must be 0 (the
// exit status is 1 otherwise).
// Usage: bench_tracking [--smoke] [Google Benchmark flags]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "cli/accuracy_plan.hpp"
#include "detect/detector.hpp"
#include "sim_us/us_generator.hpp"
#include "volume/volume.hpp"

#ifdef SONOSERVO_ALLOC_COUNTER
#include "alloc_counter.hpp"
#endif

namespace {

using namespace sonoservo;

constexpr int kDepthAxis = 2;
constexpr std::size_t kVolumes = 8;

std::vector<volume::Volume> g_volumes;

std::uint64_t steady_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}

// Eight volumes at the first accuracy-grid locations (the paper's six, then the grid), θ spread
// by the plan.
bool make_volumes() {
  sim_us::ImagingParams params;
  params.depth_axis = kDepthAxis;
  params.scale_noise(1.0);
  sim_us::Scene scene;
  host::PlanOptions popt;
  popt.trials = kVolumes;
  popt.frames_per_segment = 1;
  const host::Plan plan = host::plan_segments(popt, params, scene.instrument);
  if (!plan.ok()) {
    std::fprintf(stderr, "plan: %s\n", plan.problem.c_str());
    return false;
  }
  sim_us::Workspace ws;
  g_volumes.resize(kVolumes);
  for (std::size_t i = 0; i < kVolumes; ++i) {
    const host::FramePose p = host::frame_pose(plan.segments[i], 0, kDepthAxis);
    scene.T_i_m =
        sim_us::pose_from_tip(p.tip_mm, p.axis, p.theta_rad, params.box(), scene.instrument).T_i_m;
    const sim_us::GenerateResult r = sim_us::generate(scene, params, 1000003 + i, g_volumes[i], ws);
    if (!r.ok()) {
      std::fprintf(stderr, "generate: %.*s\n", static_cast<int>(r.message.size()),
                   r.message.data());
      return false;
    }
  }
  return true;
}

detect::DetectorOptions detector_options(detect::ShaftMethod method) {
  detect::DetectorOptions o;
  o.depth_axis = kDepthAxis;
  o.shaft_method = method;
  return o;
}

std::uint64_t sum_voxels(const volume::Volume& v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(v.voxels.data());
  const std::size_t n = v.voxels.size();
  std::uint64_t s = 0;
  for (std::size_t i = 0; i < n; ++i) s += p[i];
  return s;
}

void BM_SumVoxels(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    const volume::Volume& v = g_volumes[i++ % g_volumes.size()];
    benchmark::DoNotOptimize(v.voxels.data());
    std::uint64_t s = sum_voxels(v);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() *
                          static_cast<std::int64_t>(g_volumes.front().voxels.size()));
}
BENCHMARK(BM_SumVoxels)->Unit(benchmark::kMillisecond);

void track(benchmark::State& state, detect::ShaftMethod method) {
  detect::Detector det(detector_options(method), &steady_ns);
  std::size_t i = 0, ok = 0;
  for (auto _ : state) {
    const volume::Volume& v = g_volumes[i++ % g_volumes.size()];
    benchmark::DoNotOptimize(v.voxels.data());
    const detect::Detection& d = det.detect(v);
    benchmark::DoNotOptimize(&d);
    benchmark::ClobberMemory();
    if (d.ok()) ++ok;
  }
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() *
                          static_cast<std::int64_t>(g_volumes.front().voxels.size()));
  state.counters["ok_rate"] =
      state.iterations() > 0 ? static_cast<double>(ok) / static_cast<double>(state.iterations())
                             : 0.0;
}
void BM_Track(benchmark::State& state) {
  track(state, detect::ShaftMethod::kRobust);
}
void BM_TrackPaperSvd(benchmark::State& state) {
  track(state, detect::ShaftMethod::kPaperSvd);
}
BENCHMARK(BM_Track)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrackPaperSvd)->Unit(benchmark::kMillisecond);

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void interleaved(int samples) {
  detect::Detector det(detector_options(detect::ShaftMethod::kRobust), &steady_ns);
  for (const volume::Volume& v : g_volumes) det.detect(v);  // warm-up: scratch sized
  std::vector<double> sum_ms, det_ms, ok_ms, cand_ms, shaft_ms, marker_ms, total_ms;
  std::uint64_t sink = 0;
  std::size_t ok = 0;
  for (int i = 0; i < samples; ++i) {
    const volume::Volume& v = g_volumes[static_cast<std::size_t>(i) % g_volumes.size()];
    const std::uint64_t t0 = steady_ns();
    sink += sum_voxels(v);
    benchmark::DoNotOptimize(sink);
    const std::uint64_t t1 = steady_ns();
    const detect::Detection& d = det.detect(v);
    benchmark::DoNotOptimize(&d);
    const std::uint64_t t2 = steady_ns();
    sum_ms.push_back(1e-6 * static_cast<double>(t1 - t0));
    det_ms.push_back(1e-6 * static_cast<double>(t2 - t1));
    cand_ms.push_back(1e-3 * d.times.candidates_us);
    shaft_ms.push_back(1e-3 * d.times.shaft_us);
    marker_ms.push_back(1e-3 * d.times.marker_us);
    total_ms.push_back(1e-3 * d.times.total_us);
    if (d.ok()) {
      ++ok;
      ok_ms.push_back(det_ms.back());
    }
  }
  const double ms = median(sum_ms), md = median(det_ms);
  const double ratio = ms > 0.0 ? md / ms : 0.0;
  std::printf("\ninterleaved sum / detect (robust), %d samples over %zu volumes, %zu ok:\n",
              samples, g_volumes.size(), ok);
  std::printf("  sum of all voxels              median %8.3f ms\n", ms);
  std::printf("  Detector::detect               median %8.3f ms\n", md);
  std::printf("  ratio detect / sum             %8.2fx\n", ratio);
  if (!ok_ms.empty()) {
    std::printf("  detect, volumes with a pose    median %8.3f ms (%.2fx)\n", median(ok_ms),
                ms > 0.0 ? median(ok_ms) / ms : 0.0);
  }
  std::printf("  stages (StageTimes): candidates %.3f, shaft %.3f, marker %.3f, total %.3f ms\n",
              median(cand_ms), median(shaft_ms), median(marker_ms), median(total_ms));
  std::printf("target: median <= 4 ms, ratio <= 4x: measured %.3f ms, %.2fx (%s)\n", md, ratio,
              (md <= 4.0 && ratio <= 4.0) ? "met" : "not met");
}

// Allocator calls during 50 detect() calls after a warm-up; true when 0 (or not countable).
bool allocation_check() {
#ifdef SONOSERVO_ALLOC_COUNTER
  detect::Detector det(detector_options(detect::ShaftMethod::kRobust), &steady_ns);
  for (const volume::Volume& v : g_volumes) det.detect(v);  // warm-up
  // The counter works: one armed allocation is seen.
  test::alloc_count_start();
  void* volatile probe = std::malloc(64);
  const long probe_calls = test::alloc_count_stop();
  std::free(probe);
  if (probe_calls < 1) {
    std::printf("allocation check: the counter saw no allocation (FAIL)\n");
    return false;
  }
  test::alloc_count_start();
  for (int i = 0; i < 50; ++i) {
    const detect::Detection& d = det.detect(g_volumes[static_cast<std::size_t>(i) % kVolumes]);
    benchmark::DoNotOptimize(&d);
  }
  const long calls = test::alloc_count_stop();
  std::printf("allocation check: %ld allocator calls in 50 detect() calls after warm-up (%s)\n",
              calls, calls == 0 ? "ok" : "FAIL");
  return calls == 0;
#else
  std::printf("allocation check: skipped (allocator not interposed in this build)\n");
  return true;
#endif
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  bool smoke = false;
  static char min_time[] = "--benchmark_min_time=0.01";
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--smoke") == 0) {
      smoke = true;
      args.push_back(min_time);
    } else {
      args.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (!make_volumes()) return 1;
  benchmark::RunSpecifiedBenchmarks();
  interleaved(smoke ? 10 : 200);
  const bool alloc_ok = allocation_check();
  benchmark::Shutdown();
  return alloc_ok ? 0 : 1;
}
