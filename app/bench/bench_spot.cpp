// ldv-bench spot: laser spot detection, the paper's detector (flood fill + speckle blobs + two
// centroids) against ours (laser-on minus laser-off difference, windowed centroid), on rendered
// frames with the simulator's true spot pixel.
//  1. Table 3: for a focused, a defocused and a speckled spot on corridor surfaces, 6 clicks
//     within 10 px of the spot, each on a fresh exposure; the per-axis standard deviation of the
//     results is the repeatability (paper: 0.25-0.41 px).
//  2. Many spots at 5-140 m (corridor and lab surfaces, the lab's range targets), the seed found
//     automatically on the epipolar segment of the laser ray (2-200 m): RMS error against the
//     true pixel, detection rate where the spot is visible, and false detections on frames
//     without a spot (laser off in both frames). Clean and speckled spots alternate; the RMS
//     error is also given per kind, beside the floor a speckled spot sets: how far the centroid
//     of its noise-free light lies from the beam centre.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cli/registry.h"

#if __has_include("ldv/vision/spot.h") && __has_include("ldv/sim/render.h")
#include <opencv2/imgproc.hpp>

#include "ldv/geometry/pointing.h"
#include "ldv/sim/ldv_model.h"
#include "ldv/sim/render.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"
#include "ldv/vision/spot.h"
#define LDV_BENCH_SPOT_AVAILABLE 1
#endif

namespace {

struct Options {
  int clicks = 6;               // Table 3: clicks per spot
  int spots_per_type = 3;       // Table 3: spots per spot type
  int points_per_surface = 12;  // sweep: beam targets per surface (~400 visible spots, so a 1 %
                                // rate is several frames, not one)
  double defocus_steps = 40;    // "defocused": this far from the true best step
  double match_px = 3.0;        // a detection farther than this from the truth is wrong
  double min_focal_px = 2000;   // sweep: focal length drawn log-uniformly in this range
  double max_focal_px = 27450;
  std::uint64_t seed = 7;
};

#ifdef LDV_BENCH_SPOT_AVAILABLE
using Vec2 = Eigen::Vector2d;

enum class SpotType { focused, defocused, speckled };
const char* type_name(SpotType t) {
  switch (t) {
    case SpotType::focused: return "focused";
    case SpotType::defocused: return "defocused";
    case SpotType::speckled: return "speckled";
  }
  return "?";
}

struct Frames {
  cv::Mat on, off, off2;  // laser on at t; laser off one frame before and one frame after
  cv::Mat off_mid;        // laser off at t: the middle of a no-spot triple
  ldv::sim::SpotTruth truth;
  ldv::sim::SpotRender drawn;
  ldv::sim::CameraView view;
  ldv::geom::PanTilt ptu;
  double distance_m = 0.0;
  int focus_step = 0;
  // Intensity centroid of the noise-free laser-on minus laser-off image: where the spot's light
  // really is. With speckle it is off the beam centre (the truth pixel), and no detector working
  // on one frame pair can know by how much; its distance to the truth is the floor of the error.
  std::optional<Vec2> light_centroid;
};

// One rig and scene with everything needed to aim, render and know the truth.
struct Stage {
  std::shared_ptr<ldv::sim::World> world;
  std::unique_ptr<ldv::sim::Renderer> renderer;
  std::unique_ptr<ldv::sim::Truth> truth;
  std::string name;

  explicit Stage(const std::string& scene, std::uint64_t seed) : name(scene) {
    world =
        std::make_shared<ldv::sim::World>(ldv::sim::load_scene(ldv::sim::scene_path(scene)), seed);
    renderer = std::make_unique<ldv::sim::Renderer>(world);
    truth = std::make_unique<ldv::sim::Truth>(world);
  }

  int zoom_for_focal(double focal_px) const {
    int lo = 0, hi = world->scene().ptz.zoom_max;
    if (truth->intrinsics(hi).fx_px <= focal_px) return hi;
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      (truth->intrinsics(mid).fx_px < focal_px ? lo : hi) = mid;
    }
    return hi;
  }

  // Aims the beam at target_world and the camera near it (the spot off-centre by up to
  // offset_frac of the half field of view), renders laser on, laser off one frame earlier and one
  // frame later, and the same instant with the laser off (for the frames without a spot).
  std::optional<Frames> shoot(const Eigen::Vector3d& target_world, double focal_px,
                              double step_offset, bool speckle, double time_s,
                              std::uint64_t frame_index, std::mt19937_64& rng,
                              double offset_frac = 0.5) const {
    using namespace ldv;
    const geom::RigExtrinsics rig = truth->rig_extrinsics();
    const Eigen::Vector3d target_ldv = truth->to_ldv(target_world);
    const auto aim = geom::point_beam_at(rig, target_ldv);
    if (!aim) return std::nullopt;
    const sim::BeamHit hit = truth->beam(aim->ptu.pan_rad, aim->ptu.tilt_rad, time_s);
    if (!hit.hit || hit.person_id >= 0) return std::nullopt;
    Frames f;
    f.ptu = aim->ptu;
    f.distance_m = hit.distance_m;
    f.view.zoom_position = zoom_for_focal(focal_px);
    const geom::Intrinsics k = truth->intrinsics(f.view.zoom_position);
    const Eigen::Vector3d dir =
        (truth->to_ldv(hit.point_world) - rig.camera_t_in_ldv_m).normalized();
    const auto look =
        geom::solve_pan_tilt_for_vector(rig.camera_r0, Eigen::Vector3d::UnitZ(), dir, {});
    if (!look) return std::nullopt;
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double half_fov_x = 0.5 * k.width_px / k.fx_px, half_fov_y = 0.5 * k.height_px / k.fy_px;
    f.view.pan_rad = look->pan_rad + offset_frac * half_fov_x * u(rng);
    f.view.tilt_rad = look->tilt_rad + offset_frac * half_fov_y * u(rng);
    f.view.time_s = time_s;
    f.focus_step = static_cast<int>(std::lround(
        std::clamp(sim::true_best_focus_step(hit.distance_m) + step_offset, 0.0, 3300.0)));

    sim::RenderOptions ro;
    ro.speckle = speckle;
    ro.frame_index = frame_index;
    sim::BeamState beam;
    beam.ptu = f.ptu;
    beam.laser_on = true;
    beam.focus_step = f.focus_step;
    ro.beam = beam;
    f.on = renderer->render(f.view, ro);
    f.drawn = renderer->last_spot();
    f.truth = truth->spot(f.view, f.ptu.pan_rad, f.ptu.tilt_rad);
    sim::CameraView before = f.view;
    before.time_s = time_s - 1.0 / 30.0;
    beam.laser_on = false;
    ro.beam = beam;
    ro.frame_index = frame_index + 1;
    f.off = renderer->render(before, ro);
    sim::CameraView after = f.view;
    after.time_s = time_s + 1.0 / 30.0;
    ro.frame_index = frame_index + 2;
    f.off2 = renderer->render(after, ro);
    ro.frame_index = frame_index + 3;
    f.off_mid = renderer->render(f.view, ro);
    if (f.drawn.drawn) {
      sim::RenderOptions clean = ro;
      clean.noise = false;
      const cv::Mat off_clean = renderer->render(f.view, clean);
      beam.laser_on = true;
      clean.beam = beam;
      const cv::Mat on_clean = renderer->render(f.view, clean);
      cv::Mat a, b, diff;
      on_clean.convertTo(a, CV_32FC3);
      off_clean.convertTo(b, CV_32FC3);
      cv::Mat ch[3];
      cv::split(a - b, ch);
      const cv::Moments m = cv::moments(ch[0] + ch[1] + ch[2], false);
      if (m.m00 > 0.0) f.light_centroid = Vec2(m.m10 / m.m00, m.m01 / m.m00);
    }
    return f;
  }

  ldv::vision::SpotSearchRegion epipolar(const Frames& f) const {
    ldv::vision::SpotSearchRegion region;
    const auto seg = ldv::geom::epipolar_segment(
        truth->rig_extrinsics(), truth->intrinsics(f.view.zoom_position), f.view.pan_rad,
        f.view.tilt_rad, f.ptu.pan_rad, f.ptu.tilt_rad, 2.0, 200.0, 256);
    region.epipolar = seg.pixels;
    return region;
  }
};

// Points on a surface to aim at (quads: inside the parallelogram; boxes: the centre).
std::vector<Eigen::Vector3d> aim_points(const ldv::sim::SurfaceSpec& s, int n,
                                        std::mt19937_64& rng) {
  std::vector<Eigen::Vector3d> out;
  std::uniform_real_distribution<double> u(0.25, 0.75);
  for (int i = 0; i < n; ++i) {
    if (s.shape == ldv::sim::ShapeKind::quad)
      out.push_back(s.corner_world + u(rng) * s.edge_u_world + u(rng) * s.edge_v_world);
    else
      out.push_back(s.box_center_world);
  }
  return out;
}

bool eligible(const std::string& name) {
  for (const char* skip : {"floor", "ceiling", "ground", "skirting", "frame", "stand", "building"})
    if (name.find(skip) != std::string::npos) return false;
  return true;
}

struct Accum {
  int visible = 0, detected = 0, wrong = 0, no_spot_frames = 0, false_detections = 0;
  double sum2 = 0.0, sum_u = 0.0, floor2 = 0.0;
  int floor_n = 0;
  void add(const std::optional<ldv::vision::SpotDetection>& d, const Vec2& truth, double match,
           const std::optional<Vec2>& light = std::nullopt) {
    ++visible;
    if (light) {
      floor2 += (*light - truth).squaredNorm();
      ++floor_n;
    }
    if (!d) return;
    const double e = (d->pixel - truth).norm();
    if (e > match) {
      ++wrong;
      return;
    }
    ++detected;
    sum2 += e * e;
    sum_u += d->uncertainty_px;
  }
  double rms() const { return detected ? std::sqrt(sum2 / detected) : 0.0; }
  double floor_rms() const { return floor_n ? std::sqrt(floor2 / floor_n) : 0.0; }
  double rate() const { return visible ? static_cast<double>(detected) / visible : 0.0; }
  double false_rate() const {
    return no_spot_frames ? static_cast<double>(false_detections) / no_spot_frames : 0.0;
  }
};

int run(const Options& o, const ldv::cli::Context& ctx) {
  using namespace ldv;
  std::mt19937_64 rng(o.seed);
  cli::BenchReport r;
  r.bench = "spot";
  std::ostringstream text;
  char line[512];
  std::uint64_t frame_index = 0;

  // --- 1. Table 3 ------------------------------------------------------------------------------
  Stage corridor("corridor", o.seed);
  std::vector<const sim::SurfaceSpec*> t3_surfaces;
  for (const auto& s : corridor.world->scene().surfaces) {
    if (s.name.find("end wall") != std::string::npos ||
        s.name.find("metal box") != std::string::npos ||
        s.name.find("chalkboard (") != std::string::npos ||
        s.name.find("door") != std::string::npos)
      t3_surfaces.push_back(&s);
  }
  text << "Table 3 protocol: " << o.clicks << " clicks within 10 px of the spot, each on a fresh "
       << "exposure; per-axis standard deviation (px)\n";
  std::snprintf(line, sizeof line, "%-10s %-28s %7s %7s | %9s %9s | %9s %9s\n", "type", "surface",
                "dist_m", "r_px", "paper_sx", "paper_sy", "ours_sx", "ours_sy");
  text << line;
  nlohmann::json t3 = nlohmann::json::array();
  std::map<std::string, std::vector<double>> std_by_type_paper, std_by_type_ours;
  std::vector<double> paper_stds, ours_stds;
  int t3_paper_failures = 0, t3_ours_failures = 0;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (SpotType type : {SpotType::focused, SpotType::defocused, SpotType::speckled}) {
    for (int sidx = 0; sidx < o.spots_per_type && !t3_surfaces.empty(); ++sidx) {
      const sim::SurfaceSpec& surf =
          *t3_surfaces[static_cast<std::size_t>(sidx) % t3_surfaces.size()];
      const Eigen::Vector3d target = aim_points(surf, 1, rng)[0];
      const double offset = type == SpotType::defocused ? o.defocus_steps : 0.0;
      const bool speckle = type == SpotType::speckled;
      std::vector<Vec2> paper_px, ours_px;
      double dist = 0.0, radius = 0.0;
      for (int k = 0; k < o.clicks; ++k) {
        // Same aim and view for every click (fixed rng draw), a new exposure each time.
        std::mt19937_64 view_rng(o.seed * 1000 + static_cast<std::uint64_t>(sidx) * 10 +
                                 static_cast<std::uint64_t>(type));
        const auto f =
            corridor.shoot(target, 27450.0 * 0.5, offset, speckle, 5.0, frame_index, view_rng, 0.3);
        frame_index += 4;
        if (!f || !f->truth.visible) break;
        dist = f->distance_m;
        radius = f->drawn.radius_px;
        const double a = 6.283185307179586 * unit(rng), rr = 10.0 * std::sqrt(unit(rng));
        vision::SpotSearchRegion click;
        click.seed = f->truth.pixel + Vec2(rr * std::cos(a), rr * std::sin(a));
        click.seed_radius_px = 12.0;
        const auto p = vision::detect_spot_paper(f->on, click);
        const auto d = vision::detect_spot_difference3(f->off, f->on, f->off2, click);
        if (p)
          paper_px.push_back(p->pixel);
        else
          ++t3_paper_failures;
        if (d)
          ours_px.push_back(d->pixel);
        else
          ++t3_ours_failures;
      }
      auto axis_std = [](const std::vector<Vec2>& v, int axis) {
        if (v.size() < 2) return std::nan("");
        double m = 0.0;
        for (const auto& p : v) m += p[axis];
        m /= static_cast<double>(v.size());
        double s = 0.0;
        for (const auto& p : v) s += (p[axis] - m) * (p[axis] - m);
        return std::sqrt(s / static_cast<double>(v.size() - 1));
      };
      const double psx = axis_std(paper_px, 0), psy = axis_std(paper_px, 1);
      const double osx = axis_std(ours_px, 0), osy = axis_std(ours_px, 1);
      for (double v : {psx, psy})
        if (!std::isnan(v)) {
          paper_stds.push_back(v);
          std_by_type_paper[type_name(type)].push_back(v);
        }
      for (double v : {osx, osy})
        if (!std::isnan(v)) {
          ours_stds.push_back(v);
          std_by_type_ours[type_name(type)].push_back(v);
        }
      std::snprintf(line, sizeof line, "%-10s %-28.28s %7.2f %7.2f | %9.3f %9.3f | %9.3f %9.3f\n",
                    type_name(type), surf.name.c_str(), dist, radius, psx, psy, osx, osy);
      text << line;
      t3.push_back({{"type", type_name(type)},
                    {"surface", surf.name},
                    {"distance_m", dist},
                    {"radius_px", radius},
                    {"paper_found", paper_px.size()},
                    {"ours_found", ours_px.size()},
                    {"paper_std_px", {std::isnan(psx) ? -1.0 : psx, std::isnan(psy) ? -1.0 : psy}},
                    {"ours_std_px", {std::isnan(osx) ? -1.0 : osx, std::isnan(osy) ? -1.0 : osy}}});
    }
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
  };
  auto maxv = [](const std::vector<double>& v) {
    return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
  };

  // --- 2. Sweep over surfaces at 5-140 m -------------------------------------------------------
  Accum ours_acc, paper_acc, ours2_acc;
  std::map<int, Accum> ours_by_bin, paper_by_bin;  // distance bins
  const int bins[] = {5, 10, 20, 40, 80, 160};
  auto bin_of = [&](double d) {
    for (int b : bins)
      if (d < b) return b;
    return 999;
  };
  nlohmann::json sweep = nlohmann::json::array();
  int not_visible = 0;
  Accum ours_clean, ours_speckled, paper_clean, paper_speckled;
  int target_index = 0;
  for (const std::string& scene : {std::string("corridor"), std::string("lab")}) {
    std::unique_ptr<Stage> stage;
    try {
      stage = std::make_unique<Stage>(scene, o.seed);
    } catch (const std::exception& e) {
      r.details["skipped"][scene] = e.what();
      continue;
    }
    for (const auto& surf : stage->world->scene().surfaces) {
      if (!eligible(surf.name)) continue;
      for (const Eigen::Vector3d& target : aim_points(surf, o.points_per_surface, rng)) {
        const double focal = o.min_focal_px * std::pow(o.max_focal_px / o.min_focal_px, unit(rng));
        const double t = 1.0 + 20.0 * unit(rng);
        // Table 3's spot types in turn: a clean focused spot, then a speckled one.
        const bool speckle = (target_index++ % 2) == 1;
        const auto f = stage->shoot(target, focal, 0.0, speckle, t, frame_index, rng);
        frame_index += 4;
        if (!f) continue;
        if (!f->truth.visible ||
            !geom::in_image(stage->truth->intrinsics(f->view.zoom_position), f->truth.pixel, 3.0)) {
          ++not_visible;
          continue;
        }
        const vision::SpotSearchRegion ray = stage->epipolar(*f);
        // Ours: three frames (laser off, on, off); beside it the two-frame variant on the same
        // frames (laser off, then on).
        const auto d = vision::detect_spot_difference3(f->off, f->on, f->off2, ray);
        const auto d2 = vision::detect_spot_difference(f->on, f->off, ray);
        const auto p = vision::detect_spot_paper(f->on, ray);
        ours_acc.add(d, f->truth.pixel, o.match_px, f->light_centroid);
        ours2_acc.add(d2, f->truth.pixel, o.match_px);
        paper_acc.add(p, f->truth.pixel, o.match_px);
        (speckle ? ours_speckled : ours_clean)
            .add(d, f->truth.pixel, o.match_px, f->light_centroid);
        (speckle ? paper_speckled : paper_clean).add(p, f->truth.pixel, o.match_px);
        const int b = bin_of(f->distance_m);
        ours_by_bin[b].add(d, f->truth.pixel, o.match_px);
        paper_by_bin[b].add(p, f->truth.pixel, o.match_px);
        // No spot: laser off in all three frames (ours), in both frames (two-frame variant: the
        // later frame in the place of the laser-on one), laser off (paper).
        const auto ours_false_det =
            vision::detect_spot_difference3(f->off, f->off_mid, f->off2, ray);
        const bool ours_false = ours_false_det.has_value();
        const bool ours2_false = vision::detect_spot_difference(f->off2, f->off, ray).has_value();
        ++ours2_acc.no_spot_frames;
        ours2_acc.false_detections += ours2_false;
        const bool paper_false = vision::detect_spot_paper(f->off, ray).has_value();
        ++ours_acc.no_spot_frames;
        ++paper_acc.no_spot_frames;
        ours_acc.false_detections += ours_false;
        paper_acc.false_detections += paper_false;
        ++ours_by_bin[b].no_spot_frames;
        ++paper_by_bin[b].no_spot_frames;
        ours_by_bin[b].false_detections += ours_false;
        paper_by_bin[b].false_detections += paper_false;
        auto err = [&](const std::optional<vision::SpotDetection>& x) {
          return x ? (x->pixel - f->truth.pixel).norm() : -1.0;
        };
        sweep.push_back(
            {{"scene", scene},
             {"surface", surf.name},
             {"distance_m", f->distance_m},
             {"focal_px", stage->truth->intrinsics(f->view.zoom_position).fx_px},
             {"radius_px", f->drawn.radius_px},
             {"peak", f->drawn.peak},
             {"speckle", speckle},
             {"light_centroid_error_px",
              f->light_centroid ? (*f->light_centroid - f->truth.pixel).norm() : -1.0},
             {"ours_error_px", err(d)},
             {"ours_uncertainty_px", d ? d->uncertainty_px : -1.0},
             {"paper_error_px", err(p)},
             {"ours_false", ours_false},
             {"ours2_error_px", err(d2)},
             {"ours2_false", ours2_false},
             {"ours_px", d ? nlohmann::json{d->pixel.x(), d->pixel.y()} : nlohmann::json()},
             {"true_px", {f->truth.pixel.x(), f->truth.pixel.y()}},
             {"ours_false_px",
              ours_false_det ? nlohmann::json{ours_false_det->pixel.x(), ours_false_det->pixel.y(),
                                              ours_false_det->score, ours_false_det->area_px}
                             : nlohmann::json()},
             {"paper_false", paper_false}});
      }
    }
  }

  text << "\nSweep: spots on corridor and lab surfaces, seed from the epipolar segment (2-200 m), "
       << "best focus, clean and speckled spots in turn; match within " << o.match_px << " px\n";
  std::snprintf(line, sizeof line, "%-9s %5s | %8s %8s %6s | %8s %8s %6s\n", "dist_m<", "n",
                "paper_rms", "det", "false", "ours_rms", "det", "false");
  text << line;
  nlohmann::json by_bin = nlohmann::json::array();
  for (const auto& [b, acc] : ours_by_bin) {
    const Accum& pa = paper_by_bin[b];
    std::snprintf(line, sizeof line, "%-9d %5d | %8.3f %8.3f %6.3f | %8.3f %8.3f %6.3f\n", b,
                  acc.visible, pa.rms(), pa.rate(), pa.false_rate(), acc.rms(), acc.rate(),
                  acc.false_rate());
    text << line;
    by_bin.push_back({{"max_distance_m", b},
                      {"n", acc.visible},
                      {"paper_rms_error_px", pa.rms()},
                      {"paper_detection_rate", pa.rate()},
                      {"paper_false_detection_rate", pa.false_rate()},
                      {"ours_rms_error_px", acc.rms()},
                      {"ours_detection_rate", acc.rate()},
                      {"ours_false_detection_rate", acc.false_rate()}});
  }
  text << "(spots not visible from the camera, skipped: " << not_visible << ")\n";
  std::snprintf(line, sizeof line,
                "ours (off, on, off): %d of %d spots missed, %d false detections on %d frames "
                "without a spot; two-frame variant (off, on) on the same frames: %d missed, %d "
                "false\n",
                ours_acc.visible - ours_acc.detected, ours_acc.visible, ours_acc.false_detections,
                ours_acc.no_spot_frames, ours2_acc.visible - ours2_acc.detected,
                ours2_acc.false_detections);
  text << line;
  std::snprintf(
      line, sizeof line,
      "RMS error, clean spots: paper %.3f ours %.3f px; speckled: paper %.3f ours %.3f px "
      "(the speckled light's own centroid is %.3f px RMS from the beam centre)\n",
      paper_clean.rms(), ours_clean.rms(), paper_speckled.rms(), ours_speckled.rms(),
      ours_speckled.floor_rms());
  text << line;

  r.metric("ours_repeat_std_px", mean(ours_stds));
  r.metric("paper_repeat_std_px", mean(paper_stds));
  r.metric("ours_repeat_std_max_px", maxv(ours_stds));
  r.metric("paper_repeat_std_max_px", maxv(paper_stds));
  r.metric("ours_rms_error_px", ours_acc.rms());
  r.metric("paper_rms_error_px", paper_acc.rms());
  r.metric("ours_detection_rate", ours_acc.rate());
  r.metric("paper_detection_rate", paper_acc.rate());
  r.metric("ours_false_detection_rate", ours_acc.false_rate());
  r.metric("paper_false_detection_rate", paper_acc.false_rate());
  r.metric("ours2_detection_rate", ours2_acc.rate());
  r.metric("ours2_false_detection_rate", ours2_acc.false_rate());
  r.metric("ours2_rms_error_px", ours2_acc.rms());
  r.metric("sweep_spots", ours_acc.visible);
  r.metric("ours_missed", ours_acc.visible - ours_acc.detected);
  r.metric("ours_false_detections", ours_acc.false_detections);
  r.metric("ours2_missed", ours2_acc.visible - ours2_acc.detected);
  r.metric("ours2_false_detections", ours2_acc.false_detections);
  r.metric("ours_rms_error_clean_px", ours_clean.rms());
  r.metric("ours_rms_error_speckled_px", ours_speckled.rms());
  r.metric("paper_rms_error_clean_px", paper_clean.rms());
  r.metric("paper_rms_error_speckled_px", paper_speckled.rms());
  r.metric("ours_detection_rate_speckled", ours_speckled.rate());
  // Truth-side floor: RMS distance of the noise-free spot light's centroid from the beam centre.
  r.metric("speckled_light_centroid_rms_px", ours_speckled.floor_rms());
  r.metric("ours_mean_uncertainty_px",
           ours_acc.detected ? ours_acc.sum_u / ours_acc.detected : 0.0);
  r.target("ours_repeat_std_px", "<= 0.1");
  r.target("ours_rms_error_px", "<= 0.2");
  r.target("ours_detection_rate", ">= 0.99");
  r.target("ours_false_detection_rate", "<= 0.01");
  nlohmann::json per_type = nlohmann::json::object();
  for (const auto& [k, v] : std_by_type_ours)
    per_type[k] = {{"ours_mean_std_px", mean(v)},
                   {"paper_mean_std_px", mean(std_by_type_paper[k])}};
  r.details["table3"] = t3;
  r.details["table3_by_type"] = per_type;
  r.details["table3_failures"] = {{"paper", t3_paper_failures}, {"ours", t3_ours_failures}};
  r.details["sweep_by_distance"] = by_bin;
  r.details["sweep"] = sweep;
  r.details["sweep_counts"] = {{"visible", ours_acc.visible},
                               {"not_visible_skipped", not_visible},
                               {"ours_wrong", ours_acc.wrong},
                               {"ours2_wrong", ours2_acc.wrong},
                               {"paper_wrong", paper_acc.wrong}};
  r.text = text.str();
  return r.print(ctx);
}
#endif

int run_or_explain(const Options& o, const ldv::cli::Context& ctx) {
#ifdef LDV_BENCH_SPOT_AVAILABLE
  return run(o, ctx);
#else
  (void)o;
  (void)ctx;
  std::fprintf(stderr, "ldv-bench spot: needs ldv_vision and ldv_sim in this build\n");
  return 1;
#endif
}

LDV_REGISTER_COMMAND(
    bench, "spot", "Table 3 and a 5-140 m sweep: paper's spot detector vs ours against truth",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--clicks", o->clicks, "Table 3 clicks per spot")->check(CLI::Range(2, 50));
      sub.add_option("--spots-per-type", o->spots_per_type, "Table 3 spots per spot type")
          ->check(CLI::Range(1, 20));
      sub.add_option("--points-per-surface", o->points_per_surface,
                     "Sweep: beam targets per surface")
          ->check(CLI::Range(1, 20));
      sub.add_option("--defocus-steps", o->defocus_steps, "Focus offset of the defocused spot");
      sub.add_option("--match-px", o->match_px, "Detections farther than this from truth are wrong")
          ->check(CLI::PositiveNumber);
      sub.add_option("--seed", o->seed, "World and sampling seed");
      return [o](const ldv::cli::Context& ctx) -> int { return run_or_explain(*o, ctx); };
    });

}  // namespace
