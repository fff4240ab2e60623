// ldv-bench targets: moving-person detection on the corridor scene's walk with a still camera.
// Every frame is rendered; person boxes from the detector (ours: selective background, blob
// filtering, tracks) are matched to the simulator's true person boxes at IoU 0.5. Reports
// precision, recall and track id switches, and the same for OpenCV's MOG2 background model.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/registry.h"

#if __has_include("ldv/vision/targets.h") && __has_include("ldv/sim/render.h")
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "ldv/geometry/pointing.h"
#include "ldv/sim/render.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"
#include "ldv/vision/targets.h"
#define LDV_BENCH_TARGETS_AVAILABLE 1
#endif

namespace {

struct Options {
  std::string scene = "corridor";
  double seconds = 30.0;
  double fps = 15.0;
  double warmup_s = 1.0;       // background learning before scoring starts
  int min_truth_pixels = 300;  // smaller (or mostly hidden) people are neither hits nor misses
  int zoom = 0;
  std::uint64_t seed = 7;
  double start_s = 0.0;  // time of the walk at the first frame
  bool hog = false;
  std::string dump_dir;  // if set: every frame with truth (green) and track (magenta) boxes
  bool list_errors = false;
  bool trace = false;            // list every scored frame (not only those with errors)
  bool skip_baseline = false;    // do not run the MOG2 baseline (faster iteration)
  std::vector<std::string> set;  // overrides of TargetParams fields, "name=value"
};

#ifdef LDV_BENCH_TARGETS_AVAILABLE
struct Score {
  int tp = 0, fp = 0, fn = 0, id_switches = 0, ignored = 0;
  std::map<int, int> last_id;  // person -> last matched track id
  double precision() const { return tp + fp > 0 ? static_cast<double>(tp) / (tp + fp) : 0.0; }
  double recall() const { return tp + fn > 0 ? static_cast<double>(tp) / (tp + fn) : 0.0; }
};

// Scores one frame; returns the number of errors (false positives + misses) in it.
int score_frame(const std::vector<ldv::sim::PersonBox>& truth,
                const std::vector<ldv::vision::Track>& tracks, int min_pixels, Score* s) {
  const int errors_before = s->fp + s->fn;
  std::vector<bool> used(tracks.size(), false);
  // Greedy best-IoU matching of every true box (visible or not) so that a detection of a small
  // or hidden person is neither a false positive nor a hit.
  struct Pair {
    double iou;
    std::size_t t, d;
  };
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < truth.size(); ++t)
    for (std::size_t d = 0; d < tracks.size(); ++d) {
      if (truth[t].box.empty()) continue;
      const double iou = ldv::vision::box_iou(truth[t].box, tracks[d].box);
      if (iou >= 0.5) pairs.push_back({iou, t, d});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.iou > b.iou; });
  std::vector<bool> truth_used(truth.size(), false);
  for (const Pair& p : pairs) {
    if (truth_used[p.t] || used[p.d]) continue;
    truth_used[p.t] = used[p.d] = true;
    if (truth[p.t].pixels < min_pixels) {
      ++s->ignored;
      continue;
    }
    ++s->tp;
    const int pid = truth[p.t].person_id, tid = tracks[p.d].id;
    auto it = s->last_id.find(pid);
    if (it != s->last_id.end() && it->second != tid) ++s->id_switches;
    s->last_id[pid] = tid;
  }
  for (std::size_t t = 0; t < truth.size(); ++t)
    if (!truth_used[t] && truth[t].pixels >= min_pixels && !truth[t].box.empty()) ++s->fn;
  for (std::size_t d = 0; d < tracks.size(); ++d)
    if (!used[d]) ++s->fp;  // every reported track counts: the walk has only people
  return s->fp + s->fn - errors_before;
}

// The TargetParams fields --set can change (experiments; the defaults are what is reported).
bool set_param(ldv::vision::TargetParams* p, const std::string& key, double v) {
  if (key == "clear_vacated")
    p->clear_vacated = v != 0.0;
  else if (key == "slow_fg_only_near_tracks")
    p->slow_fg_only_near_tracks = v != 0.0;
  else if (key == "coast_velocity_decay")
    p->coast_velocity_decay = v;
  else if (key == "bg_rate")
    p->bg_rate = v;
  else if (key == "bg_rate_foreground")
    p->bg_rate_foreground = v;
  else if (key == "use_motion_extent")
    p->use_motion_extent = v != 0.0;
  else if (key == "motion_lag_frames")
    p->motion_lag_frames = static_cast<int>(v);
  else if (key == "ghost_edge_ratio")
    p->ghost_edge_ratio = v;
  else
    return false;
  return true;
}

int run(const Options& o, const ldv::cli::Context& ctx) {
  using namespace ldv;
  auto world = std::make_shared<sim::World>(sim::load_scene(sim::scene_path(o.scene)), o.seed);
  sim::Renderer renderer(world);
  sim::Truth truth(world);
  // A still camera looking at where the first person walks (the operator's framing).
  sim::CameraView view;
  view.zoom_position = o.zoom;
  const auto people0 = truth.people(0.0);
  if (!people0.empty()) {
    const geom::RigExtrinsics rig = truth.rig_extrinsics();
    Eigen::Vector3d mid = Eigen::Vector3d::Zero();
    for (const auto& p : people0) mid += 0.5 * (p.head_world + p.feet_world);
    mid /= static_cast<double>(people0.size());
    const Eigen::Vector3d dir = (truth.to_ldv(mid) - rig.camera_t_in_ldv_m).normalized();
    if (auto pt =
            geom::solve_pan_tilt_for_vector(rig.camera_r0, Eigen::Vector3d::UnitZ(), dir, {})) {
      view.pan_rad = pt->pan_rad;
      view.tilt_rad = pt->tilt_rad;
    }
  }
  auto box_json = [](const cv::Rect& b) { return nlohmann::json{b.x, b.y, b.width, b.height}; };
  nlohmann::json error_frames = nlohmann::json::array();
  auto run_detector = [&](vision::TargetParams params, const std::string& label,
                          double* ms_per_frame) {
    vision::TargetDetector det(params);
    Score s;
    const int frames = static_cast<int>(o.seconds * o.fps);
    double total_ms = 0.0;
    const bool dump = !o.dump_dir.empty() && label == "ours";
    if (dump) std::filesystem::create_directories(o.dump_dir);
    for (int k = 0; k < frames; ++k) {
      view.time_s = o.start_s + k / o.fps;
      sim::RenderOptions ro;
      ro.frame_index = static_cast<std::uint64_t>(k);
      const cv::Mat frame = renderer.render(view, ro);
      const auto t0 = std::chrono::steady_clock::now();
      const auto tracks = det.update(frame);
      total_ms +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const auto boxes = truth.person_boxes(view);
      if (dump) {
        cv::Mat out = frame.clone();
        for (const auto& b : boxes) cv::rectangle(out, b.box, cv::Scalar(0, 255, 0), 1);
        for (const auto& t : tracks) cv::rectangle(out, t.box, cv::Scalar(255, 0, 255), 1);
        char name[64];
        std::snprintf(name, sizeof name, "/frame_%04d.png", k);
        cv::imwrite(o.dump_dir + name, out);
        if (!boxes.empty() && !det.background().empty()) {
          // Close-up around the first person: frame, background model, foreground (x4).
          const cv::Rect& b = boxes.front().box;
          const cv::Rect roi = cv::Rect(b.x - b.width * 2, b.y - 10, b.width * 5, b.height + 20) &
                               cv::Rect(0, 0, frame.cols, frame.rows);
          cv::Mat bg8, fg3, row;
          det.background().convertTo(bg8, CV_8UC3);
          cv::cvtColor(det.foreground(), fg3, cv::COLOR_GRAY2BGR);
          cv::hconcat(std::vector<cv::Mat>{out(roi), bg8(roi), fg3(roi)}, row);
          cv::resize(row, row, cv::Size(), 4, 4, cv::INTER_NEAREST);
          std::snprintf(name, sizeof name, "/zoom_%04d.png", k);
          cv::imwrite(o.dump_dir + name, row);
        }
      }
      if (k / o.fps < o.warmup_s) continue;
      const int errors = score_frame(boxes, tracks, o.min_truth_pixels, &s);
      if ((errors > 0 || o.trace) && o.list_errors && label == "ours") {
        nlohmann::json row{{"frame", k}, {"time_s", view.time_s}, {"errors", errors}};
        for (const auto& b : boxes) row["truth"].push_back(box_json(b.box));
        for (const auto& t : tracks) {
          row["tracks"].push_back(box_json(t.box));
          row["track_ids"].push_back(t.id);
          row["track_appearance"].push_back(t.appearance);
        }
        for (const auto& b : det.detections()) row["detections"].push_back(box_json(b));
        error_frames.push_back(row);
      }
    }
    *ms_per_frame = frames > 0 ? total_ms / frames : 0.0;
    return s;
  };
  vision::TargetParams ours;
  ours.use_hog = o.hog;
  for (const std::string& kv : o.set) {
    const auto eq = kv.find('=');
    const std::string key = kv.substr(0, eq);
    const double v = eq == std::string::npos ? 1.0 : std::stod(kv.substr(eq + 1));
    if (!set_param(&ours, key, v)) {
      std::fprintf(stderr, "ldv-bench targets: unknown --set %s\n", key.c_str());
      return 2;
    }
  }
  double ours_ms = 0.0, mog_ms = 0.0;
  const Score s = run_detector(ours, "ours", &ours_ms);
  vision::TargetParams mog = ours;
  mog.background = vision::BackgroundKind::mog2;
  mog.use_appearance = false;  // the baseline is motion only (OpenCV's MOG2 model)
  const Score m = o.skip_baseline ? Score{} : run_detector(mog, "mog2", &mog_ms);

  cli::BenchReport r;
  r.bench = "targets";
  r.metric("precision", s.precision());
  r.metric("recall", s.recall());
  r.metric("id_switches", s.id_switches);
  r.metric("ms_per_frame", ours_ms);
  r.metric("mog2_precision", m.precision());
  r.metric("mog2_recall", m.recall());
  r.metric("mog2_id_switches", m.id_switches);
  r.target("precision", ">= 0.95");
  r.target("recall", ">= 0.95");
  r.details["counts"] = {{"tp", s.tp}, {"fp", s.fp}, {"fn", s.fn}, {"ignored_small", s.ignored}};
  r.details["mog2_counts"] = {{"tp", m.tp}, {"fp", m.fp}, {"fn", m.fn}};
  r.details["setup"] = {{"scene", o.scene},
                        {"seed", o.seed},
                        {"start_s", o.start_s},
                        {"seconds", o.seconds},
                        {"fps", o.fps},
                        {"warmup_s", o.warmup_s},
                        {"min_truth_pixels", o.min_truth_pixels},
                        {"camera_pan_rad", view.pan_rad},
                        {"camera_tilt_rad", view.tilt_rad},
                        {"zoom", o.zoom},
                        {"hog", o.hog}};
  if (o.list_errors) r.details["error_frames"] = error_frames;
  std::ostringstream text;
  text << "Moving-target detection on '" << o.scene << "', still camera, " << o.seconds << " s at "
       << o.fps << " fps (scored after " << o.warmup_s << " s), IoU 0.5 against true boxes\n"
       << "ours: tp " << s.tp << " fp " << s.fp << " fn " << s.fn << " id switches "
       << s.id_switches << " (" << ours_ms << " ms/frame)\n"
       << "mog2: tp " << m.tp << " fp " << m.fp << " fn " << m.fn << " id switches "
       << m.id_switches << " (" << mog_ms << " ms/frame)\n";
  r.text = text.str();
  return r.print(ctx);
}
#endif

int run_or_explain(const Options& o, const ldv::cli::Context& ctx) {
#ifdef LDV_BENCH_TARGETS_AVAILABLE
  return run(o, ctx);
#else
  (void)o;
  (void)ctx;
  std::fprintf(stderr, "ldv-bench targets: needs ldv_vision and ldv_sim in this build\n");
  return 1;
#endif
}

LDV_REGISTER_COMMAND(
    bench, "targets",
    "Moving-person detection on the corridor walk: precision, recall, id switches",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--scene", o->scene, "Scene name (assets/scenes)");
      sub.add_option("--seconds", o->seconds, "Length of the walk to render")
          ->check(CLI::PositiveNumber);
      sub.add_option("--fps", o->fps, "Frame rate")->check(CLI::PositiveNumber);
      sub.add_option("--warmup-s", o->warmup_s, "Unscored start")->check(CLI::NonNegativeNumber);
      sub.add_option("--min-truth-pixels", o->min_truth_pixels,
                     "Smaller true people are not scored");
      sub.add_option("--zoom", o->zoom, "Camera zoom position");
      sub.add_option("--seed", o->seed, "World seed");
      sub.add_option("--start-s", o->start_s, "Walk time at the first frame")
          ->check(CLI::NonNegativeNumber);
      sub.add_flag("--hog", o->hog, "Also run the HOG people detector");
      sub.add_option("--dump-dir", o->dump_dir, "Write every frame with truth and track boxes");
      sub.add_flag("--list-errors", o->list_errors, "List the frames with errors (JSON details)");
      sub.add_flag("--trace", o->trace, "With --list-errors: list every scored frame");
      sub.add_option("--set", o->set, "Override a detector parameter: name=value (repeatable)");
      sub.add_flag("--skip-baseline", o->skip_baseline,
                   "Do not run the MOG2 baseline (its metrics read 0)");
      return [o](const ldv::cli::Context& ctx) -> int { return run_or_explain(*o, ctx); };
    });

}  // namespace
