// ldv-bench segment: the paper's mean-shift segmentation (OpenCV pyrMeanShiftFiltering + region
// labelling) against ours (Lab mean shift on a reduced image, parallel, boundary refinement) on
// rendered corridor and lab frames: milliseconds per frame in the same run, and agreement with
// the simulator's surface-id map (adjusted Rand index, boundary recall). Also lists the surface
// candidates ours proposes next to the true person, with what surface they really are.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/registry.h"

#if __has_include("ldv/vision/segmentation.h") && __has_include("ldv/sim/render.h")
#include "ldv/geometry/pointing.h"
#include "ldv/sim/render.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"
#include "ldv/vision/segmentation.h"
#include "ldv/vision/surfaces.h"
#define LDV_BENCH_SEGMENT_AVAILABLE 1
#endif

namespace {

struct Options {
  std::vector<std::string> scenes{"corridor", "lab"};
  int views = 3;    // camera views per scene
  int repeats = 3;  // timing repeats of ours per frame (the median is kept)
  std::uint64_t seed = 7;
};

#ifdef LDV_BENCH_SEGMENT_AVAILABLE
double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Views spread around the rig's forward direction; the first is straight ahead at wide zoom.
std::vector<ldv::sim::CameraView> make_views(int n) {
  std::vector<ldv::sim::CameraView> v;
  const double pans[] = {0.0, -0.25, 0.25, -0.12, 0.12, 0.0};
  const double tilts[] = {0.0, 0.05, -0.05, 0.1, -0.1, 0.15};
  const int zooms[] = {0, 0, 0, 2000, 2000, 4000};
  for (int i = 0; i < n; ++i) {
    ldv::sim::CameraView c;
    c.pan_rad = pans[i % 6];
    c.tilt_rad = tilts[i % 6];
    c.zoom_position = zooms[i % 6];
    c.time_s = 2.0 + 3.0 * i;
    v.push_back(c);
  }
  return v;
}

int run(const Options& o, const ldv::cli::Context& ctx) {
  using namespace ldv;
  cli::BenchReport r;
  r.bench = "segment";
  std::ostringstream text;
  text << "Mean-shift segmentation: OpenCV pyrMeanShiftFiltering + labelling (baseline) vs ours\n"
       << "(Lab mean shift on a 1/" << vision::FastSegmentParams{}.downscale << " image, "
       << vision::FastSegmentParams{}.threads
       << " parallel stripes, boundary refinement), on rendered frames; agreement with the\n"
       << "simulator's surface-id map (people included).\n\n";
  char line[512];
  std::snprintf(line, sizeof line, "%-10s %-4s %10s %10s %8s %8s %8s %8s %6s %6s\n", "scene",
                "view", "base_ms", "ours_ms", "base_ARI", "ours_ARI", "base_BR", "ours_BR",
                "n_base", "n_ours");
  text << line;
  nlohmann::json rows = nlohmann::json::array();
  std::vector<double> base_ms, ours_ms, base_ari, ours_ari, base_br, ours_br;
  vision::SegmentTimings stage_sum;
  int frames = 0;
  nlohmann::json candidates = nlohmann::json::array();
  for (const std::string& name : o.scenes) {
    std::shared_ptr<sim::World> world;
    try {
      world = std::make_shared<sim::World>(sim::load_scene(sim::scene_path(name)), o.seed);
    } catch (const std::exception& e) {
      text << name << ": skipped (" << e.what() << ")\n";
      r.details["skipped"][name] = e.what();
      continue;
    }
    sim::Renderer renderer(world);
    sim::Truth truth(world);
    const auto views = make_views(o.views);
    for (std::size_t vi = 0; vi < views.size(); ++vi) {
      const sim::CameraView& view = views[vi];
      sim::RenderOptions ro;
      ro.draw_spot = false;
      ro.frame_index = vi;
      const cv::Mat frame = renderer.render(view, ro);
      const cv::Mat ids = renderer.surface_id_map(view, true);
      auto t0 = std::chrono::steady_clock::now();
      const vision::Segmentation base = vision::segment_baseline(frame);
      const double t_base = ms_since(t0);
      std::vector<double> t_ours;
      vision::Segmentation ours;
      for (int k = 0; k < std::max(1, o.repeats); ++k) {
        vision::SegmentTimings tm;
        t0 = std::chrono::steady_clock::now();
        ours = vision::segment_fast(frame, {}, &tm);
        t_ours.push_back(ms_since(t0));
        stage_sum.reduce_ms += tm.reduce_ms;
        stage_sum.mean_shift_ms += tm.mean_shift_ms;
        stage_sum.label_ms += tm.label_ms;
        stage_sum.refine_ms += tm.refine_ms;
        stage_sum.describe_ms += tm.describe_ms;
      }
      std::sort(t_ours.begin(), t_ours.end());
      const double t_fast = t_ours[t_ours.size() / 2];
      const int ignore = -2;  // no truth label is ignored: sky (-1) is a region too
      const double a_base = vision::adjusted_rand_index(base.labels, ids, 1, ignore);
      const double a_ours = vision::adjusted_rand_index(ours.labels, ids, 1, ignore);
      const double b_base = vision::boundary_recall(base.labels, ids, 2);
      const double b_ours = vision::boundary_recall(ours.labels, ids, 2);
      base_ms.push_back(t_base);
      ours_ms.push_back(t_fast);
      base_ari.push_back(a_base);
      ours_ari.push_back(a_ours);
      base_br.push_back(b_base);
      ours_br.push_back(b_ours);
      ++frames;
      std::snprintf(line, sizeof line,
                    "%-10s %-4zu %10.1f %10.1f %8.4f %8.4f %8.3f %8.3f %6zu %6zu\n", name.c_str(),
                    vi, t_base, t_fast, a_base, a_ours, b_base, b_ours, base.regions.size(),
                    ours.regions.size());
      text << line;
      rows.push_back({{"scene", name},
                      {"view", vi},
                      {"pan_rad", view.pan_rad},
                      {"tilt_rad", view.tilt_rad},
                      {"zoom", view.zoom_position},
                      {"baseline_ms", t_base},
                      {"ours_ms", t_fast},
                      {"baseline_ari", a_base},
                      {"ours_ari", a_ours},
                      {"baseline_boundary_recall", b_base},
                      {"ours_boundary_recall", b_ours},
                      {"baseline_regions", base.regions.size()},
                      {"ours_regions", ours.regions.size()}});
      // Surface candidates next to the true person (the engine would use its own detection).
      std::vector<cv::Rect> people;
      for (const auto& pb : truth.person_boxes(view))
        if (pb.pixels > 100) people.push_back(pb.box);
      if (!people.empty()) {
        const auto cands = vision::rank_surfaces(ours, people);
        for (std::size_t k = 0; k < std::min<std::size_t>(3, cands.size()); ++k) {
          const auto& c = cands[k];
          const cv::Point aim(static_cast<int>(std::lround(c.aim_px.x())),
                              static_cast<int>(std::lround(c.aim_px.y())));
          const int sid = ids.at<int>(aim);
          const sim::SurfaceSpec* spec = world->scene().surface(sid);
          candidates.push_back({{"scene", name},
                                {"view", vi},
                                {"rank", k + 1},
                                {"aim_px", {c.aim_px.x(), c.aim_px.y()}},
                                {"score", c.score},
                                {"true_surface_id", sid},
                                {"true_surface", spec ? spec->name : std::string("(none)")},
                                {"on_person", sid >= sim::kPersonIdBase}});
        }
      }
    }
  }
  if (frames == 0) {
    std::fprintf(stderr, "ldv-bench segment: no scene could be loaded\n");
    return 1;
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  };
  const double mb = mean(base_ms), mo = mean(ours_ms);
  r.metric("baseline_ms_per_frame", mb);
  r.metric("ours_ms_per_frame", mo);
  r.metric("speedup", mo > 0.0 ? mb / mo : 0.0);
  r.metric("baseline_ari", mean(base_ari));
  r.metric("ours_ari", mean(ours_ari));
  r.metric("ari_ratio", mean(base_ari) > 0.0 ? mean(ours_ari) / mean(base_ari) : 0.0);
  r.metric("baseline_boundary_recall", mean(base_br));
  r.metric("ours_boundary_recall", mean(ours_br));
  r.target("speedup", ">= 10");
  r.target("ari_ratio", ">= 0.95");
  const double n = static_cast<double>(frames * std::max(1, o.repeats));
  r.details["ours_stage_ms"] = {{"reduce", stage_sum.reduce_ms / n},
                                {"mean_shift", stage_sum.mean_shift_ms / n},
                                {"label", stage_sum.label_ms / n},
                                {"refine", stage_sum.refine_ms / n},
                                {"describe", stage_sum.describe_ms / n}};
  r.details["frames"] = rows;
  r.details["surface_candidates"] = candidates;
  r.details["hardware_note"] = "wall-clock on the shared 2-core machine; both methods in one run";
  text << "\nours per stage (ms): reduce " << stage_sum.reduce_ms / n << ", mean shift "
       << stage_sum.mean_shift_ms / n << ", label " << stage_sum.label_ms / n << ", refine "
       << stage_sum.refine_ms / n << ", describe " << stage_sum.describe_ms / n << "\n";
  if (!candidates.empty()) {
    text << "\nsurface candidates next to the true person (ours):\n";
    for (const auto& c : candidates)
      text << "  " << c["scene"].get<std::string>() << " view " << c["view"].get<int>() << " #"
           << c["rank"].get<int>() << ": " << c["true_surface"].get<std::string>()
           << (c["on_person"].get<bool>() ? "  (ON THE PERSON)" : "") << "\n";
  }
  r.text = text.str();
  return r.print(ctx);
}
#endif

int run_or_explain(const Options& o, const ldv::cli::Context& ctx) {
#ifdef LDV_BENCH_SEGMENT_AVAILABLE
  return run(o, ctx);
#else
  (void)o;
  (void)ctx;
  std::fprintf(stderr, "ldv-bench segment: needs ldv_vision and ldv_sim in this build\n");
  return 1;
#endif
}

LDV_REGISTER_COMMAND(
    bench, "segment", "Mean-shift segmentation: OpenCV baseline vs ours, speed and ARI vs truth",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--scenes", o->scenes, "Scene names (assets/scenes)");
      sub.add_option("--views", o->views, "Camera views per scene")->check(CLI::Range(1, 6));
      sub.add_option("--repeats", o->repeats, "Timing repeats for ours")->check(CLI::Range(1, 20));
      sub.add_option("--seed", o->seed, "World seed");
      return [o](const ldv::cli::Context& ctx) -> int { return run_or_explain(*o, ctx); };
    });

}  // namespace
