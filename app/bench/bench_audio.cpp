// ldv-bench audio: the voice pipeline on the simulated corridor (issue #7). For the metal box, the
// end wall and a patch of retro tape on the end wall at about 30 m, the simulated LDV's velocity
// is captured while the person talks, and STOI / segmental SNR / log-spectral distance of the raw
// velocity, the band-passed velocity and the fully enhanced audio are computed against the clean
// speech pressure at the spot (the simulator's truth, used here only). Also: block latency from
// velocity in to audio out, CPU seconds per second of audio at 48 kHz, and underruns of a
// 10-minute run into the null sink. A synthetic control (the espeak-ng phrases as a velocity at a
// known SNR, with spikes) shows what the pipeline does where the signal allows it.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cli/registry.h"

#if __has_include("ldv/audio/pipeline.h")
#include "ldv/audio/pipeline.h"
#include "ldv/audio/quality.h"
#include "ldv/audio/recorder.h"
#include "ldv/audio/resampler.h"
#include "ldv/audio/sink.h"
#define LDV_BENCH_AUDIO 1
#endif
#if defined(LDV_BENCH_AUDIO) && __has_include("ldv/sim/sim_ldv.h") && \
                                              __has_include("ldv/sim/sim_devices.h")
#include "ldv/geometry/pointing.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/sim_ldv.h"
#include "ldv/sim/world.h"
#define LDV_BENCH_AUDIO_SIM 1
#endif

#ifdef LDV_BENCH_AUDIO
namespace {

using namespace ldv;
using namespace ldv::audio;

struct Options {
  std::uint64_t seed = 7;
  double capture_s = 24.0;  // covers the person's first three talk intervals
  double underrun_minutes = 10.0;
  std::size_t block_frames = 384;  // 8 ms at 48 kHz
  bool retro_tape = true;          // stick a retro-tape patch on the end wall (see below)
  std::string save_dir;            // write WAVs of each variant here
  std::string phrase;              // the speaker's phrase (assets/speech/<phrase>.wav); empty: the
                                   // scene's (phrase_a). Held-out tuning runs use phrase_b.
};

constexpr int kInRate = 48000;
constexpr int kProcRate = 16000;

std::vector<double> to_double(const std::vector<float>& v) {
  return {v.begin(), v.end()};
}

// The three variants the issue asks for, through the same pipeline code.
PipelineConfig variant(const std::string& name, int out_rate) {
  PipelineConfig c;
  c.input_rate_hz = kInRate;
  c.output_rate_hz = out_rate;
  c.velocity_range_mm_s_per_v = 1.0;
  if (name == "bandpass" || name == "bandpass_despiked") {
    c.spike_repair = name == "bandpass_despiked";
    c.burst_repair = false;
    c.enhancer = false;
    c.agc = false;
    c.limiter = false;
    c.fixed_gain_db = 0.0;  // keep m/s: nothing clips, the metrics are gain-invariant anyway
  }
  return c;
}

struct Processed {
  std::vector<double> out;  // at the output rate, aligned with the input (delay removed)
  double latency_s = 0.0;
  double cpu_s = 0.0;
  double max_block_s = 0.0;      // wall time of the slowest block (includes preemption)
  double p99_block_cpu_s = 0.0;  // 99th percentile of per-block thread CPU time
  std::uint64_t spikes = 0;
};

// Runs velocity (m/s at 48 kHz) through a pipeline in blocks and removes its nominal delay.
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

Processed run_pipeline(const PipelineConfig& cfg, const std::vector<double>& velocity,
                       std::size_t block) {
  VoicePipeline p(cfg);
  std::vector<float> out;
  out.reserve(velocity.size() * std::size_t(cfg.output_rate_hz) / kInRate + 1024);
  Processed r;
  std::vector<double> cpu_per_block;
  const std::clock_t c0 = std::clock();
  for (std::size_t i = 0; i < velocity.size(); i += block) {
    const std::size_t n = std::min(block, velocity.size() - i);
    const auto t0 = std::chrono::steady_clock::now();
    const double c_start = thread_cpu_s();
    p.process_velocity(std::span<const double>(velocity).subspan(i, n), out);
    cpu_per_block.push_back(thread_cpu_s() - c_start);
    r.max_block_s =
        std::max(r.max_block_s,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  if (!cpu_per_block.empty()) {
    auto it = cpu_per_block.begin() + std::ptrdiff_t(0.99 * double(cpu_per_block.size() - 1));
    std::nth_element(cpu_per_block.begin(), it, cpu_per_block.end());
    r.p99_block_cpu_s = *it;
  }
  r.cpu_s = double(std::clock() - c0) / CLOCKS_PER_SEC;
  r.latency_s = p.latency_s();
  r.spikes = p.stats().spikes.spikes;
  const auto d = std::size_t(std::lround(r.latency_s * cfg.output_rate_hz));
  r.out.assign(out.begin() + std::ptrdiff_t(std::min(d, out.size())), out.end());
  return r;
}

struct Scores {
  double stoi = NAN, segsnr_db = NAN, lsd_db = NAN;
};

Scores score(const std::vector<double>& clean, const std::vector<double>& x, double fs) {
  Scores s;
  const std::size_t n = std::min(clean.size(), x.size());
  std::span<const double> a(clean.data(), n), b(x.data(), n);
  s.stoi = stoi(a, b, fs);
  s.segsnr_db = segmental_snr_db(a, b, fs);
  s.lsd_db = log_spectral_distance_db(a, b, fs);
  return s;
}

nlohmann::json to_json(const Scores& s) {
  return {{"stoi", s.stoi}, {"segsnr_db", s.segsnr_db}, {"lsd_db", s.lsd_db}};
}

struct Evaluation {
  Scores raw, bandpass, bandpass_despiked, enhanced;
  std::uint64_t spikes_repaired = 0;
  double enhanced_snr_estimate_db = NAN;
};

// Scores the raw / band-passed / enhanced versions of `velocity` against `clean` (both 48 kHz).
Evaluation evaluate(const std::vector<double>& clean48, const std::vector<double>& velocity,
                    std::size_t block, const std::string& save_prefix) {
  Evaluation e;
  // The 16 kHz outputs are compared with the clean speech through the same band-pass (same phase,
  // same delay): the metrics then measure noise and distortion, not the filter's phase.
  const std::vector<double> clean16 =
      run_pipeline(variant("bandpass", kProcRate), clean48, block).out;
  e.raw = score(clean48, velocity, kInRate);
  const Processed bp = run_pipeline(variant("bandpass", kProcRate), velocity, block);
  const Processed bps = run_pipeline(variant("bandpass_despiked", kProcRate), velocity, block);
  const Processed full = run_pipeline(variant("full", kProcRate), velocity, block);
  e.bandpass = score(clean16, bp.out, kProcRate);
  e.bandpass_despiked = score(clean16, bps.out, kProcRate);
  e.enhanced = score(clean16, full.out, kProcRate);
  e.spikes_repaired = full.spikes;
  if (!save_prefix.empty()) {
    auto save = [&](const std::string& name, const std::vector<double>& x, int rate, double gain) {
      std::vector<float> f(x.size());
      for (std::size_t i = 0; i < x.size(); ++i) f[i] = float(std::clamp(x[i] * gain, -1.0, 1.0));
      if (auto r = open_audio_recording(save_prefix + name + ".wav", rate); r.ok())
        (void)(*r)->write(std::span<const float>(f));
    };
    auto norm = [](const std::vector<double>& x) {
      double m = 0.0;
      for (double v : x) m = std::max(m, std::abs(v));
      return m > 0.0 ? 0.5 / m : 1.0;
    };
    save("clean", clean16, kProcRate, norm(clean16));
    save("raw", velocity, kInRate, norm(velocity));
    save("bandpass", bp.out, kProcRate, norm(bp.out));
    save("enhanced", full.out, kProcRate, 1.0);
  }
  return e;
}

// A replay of captured velocity on the shared clock (bench-local): read() waits in device time
// until the block exists, as the simulator and a sound card do.
class ReplaySource final : public VelocitySource {
 public:
  ReplaySource(std::shared_ptr<Clock> clock, std::vector<double> v)
      : clock_(std::move(clock)), v_(std::move(v)) {}
  double sample_rate_hz() const override { return kInRate; }
  Result<VelocityBlock> read(std::size_t frames, double) override {
    VelocityBlock b;
    b.start_time_s = double(pos_) / kInRate;
    clock_->sleep_until(double(pos_ + frames) / kInRate);
    b.volts.resize(frames);
    for (std::size_t i = 0; i < frames; ++i, ++pos_)
      b.volts[i] = float(v_[pos_ % v_.size()] * 1000.0);
    return b;
  }

 private:
  std::shared_ptr<Clock> clock_;
  std::vector<double> v_;
  std::size_t pos_ = 0;
};

struct UnderrunRun {
  std::uint64_t underruns = 0;       // compute charged as the block's thread CPU time
  std::uint64_t underruns_wall = 0;  // a second sink, charged with wall time
  double audio_s = 0.0, cpu_s = 0.0, max_block_ms = 0.0, mean_block_ms = 0.0;
  double max_block_wall_ms = 0.0;
};

// The live path for `minutes` of device time: source -> pipeline (48 kHz out) -> null sink whose
// buffer is primed with two blocks (one block of slack). FastClock; each block's measured
// processing time is spent on the clock before its audio reaches the sink, so a block slower than
// the slack shows as an underrun.
UnderrunRun underrun_run(const std::vector<double>& velocity, double minutes, std::size_t block) {
  // Two clocks advance through the same blocks: one is charged each block's thread CPU time (our
  // compute), the other its wall time (compute plus whatever the shared host added).
  auto clock = std::make_shared<FastClock>();
  auto wall_clock = std::make_shared<FastClock>();
  ReplaySource src(clock, velocity);
  NullSinkConfig sc;
  sc.sample_rate_hz = 48000;
  sc.buffer_s = 0.1;
  // Playback starts with two blocks queued: one block of slack for the compute of the next.
  sc.prefill_s = 2.0 * double(block) / kInRate;
  NullSink sink(clock, sc), sink_wall(wall_clock, sc);
  VoicePipeline p(variant("full", 48000));
  std::vector<float> out;
  UnderrunRun r;
  const std::clock_t c0 = std::clock();
  double sum_ms = 0.0;
  std::uint64_t blocks = 0;
  while (r.audio_s < minutes * 60.0) {
    auto b = src.read(block, 1.0);
    wall_clock->sleep_until(clock->now_s());
    const auto t0 = std::chrono::steady_clock::now();
    const double c_start = thread_cpu_s();
    out.clear();
    p.process(*b, out);
    const double cpu = thread_cpu_s() - c_start;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    clock->sleep_for(cpu);
    wall_clock->sleep_for(wall);
    (void)sink.write(out);
    (void)sink_wall.write(out);
    r.audio_s += double(block) / kInRate;
    r.max_block_ms = std::max(r.max_block_ms, 1e3 * cpu);
    r.max_block_wall_ms = std::max(r.max_block_wall_ms, 1e3 * wall);
    sum_ms += 1e3 * cpu;
    ++blocks;
  }
  r.cpu_s = double(std::clock() - c0) / CLOCKS_PER_SEC;
  r.underruns = sink.stats().underruns;
  r.underruns_wall = sink_wall.stats().underruns;
  r.mean_block_ms = sum_ms / double(std::max<std::uint64_t>(1, blocks));
  return r;
}

// Synthetic control: the espeak-ng phrases as a surface velocity of 1 um/s RMS (active) with
// white noise over 0-24 kHz at a given SNR in the speech band, plus speckle-like spikes.
std::vector<double> load_phrases() {
  std::vector<double> speech16;
  const std::filesystem::path dir = std::filesystem::path(LDV_SOURCE_DIR) / "assets" / "speech";
  for (const char* f : {"phrase_a.wav", "phrase_b.wav", "phrase_c.wav", "phrase_d.wav"}) {
    auto d = read_wav((dir / f).string());
    if (!d.ok() || d->sample_rate_hz != 16000) continue;
    speech16.insert(speech16.end(), d->samples.begin(), d->samples.end());
    speech16.insert(speech16.end(), 6400, 0.0);  // 0.4 s pause
  }
  return speech16;
}

struct Synthetic {
  std::vector<double> clean48, velocity48;
  double snr_db = 0.0;
};

Synthetic make_synthetic(const std::vector<double>& speech16, double band_snr_db,
                         std::uint64_t seed) {
  Synthetic s;
  s.snr_db = band_snr_db;
  s.clean48 = resample(speech16, 16000, kInRate);
  double e = 0.0;
  for (double v : s.clean48) e += v * v;
  const double rms = std::sqrt(e / double(s.clean48.size()));
  const double speech_rms_m_s = 1e-6;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  // Noise RMS over 0-24 kHz such that the part in 100-4000 Hz is band_snr_db below the speech.
  const double band_fraction = (4000.0 - 100.0) / 24000.0;
  const double sigma =
      speech_rms_m_s * std::pow(10.0, -band_snr_db / 20.0) / std::sqrt(band_fraction);
  s.velocity48.resize(s.clean48.size());
  for (std::size_t i = 0; i < s.clean48.size(); ++i)
    s.velocity48[i] = s.clean48[i] / rms * speech_rms_m_s + sigma * g(rng);
  // Spikes: raised-cosine pulses of 0.05-0.3 ms carrying lambda/(4 pi) * dphi of displacement.
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 2000; i + 40 < s.velocity48.size(); i += std::size_t(2000 + 8000 * u(rng))) {
    const double dphi = (u(rng) < 0.5 ? -1.0 : 1.0) * (0.5 + 5.8 * u(rng));
    const auto len = std::size_t(std::max(1.0, (0.05e-3 + 0.25e-3 * u(rng)) * kInRate));
    const double area = 633e-9 / (4.0 * 3.14159265358979) * dphi;
    for (std::size_t k = 0; k < len; ++k)
      s.velocity48[i + k] +=
          area / (double(len) / kInRate) *
          (1.0 - std::cos(2.0 * 3.14159265358979 * (double(k) + 0.5) / double(len)));
  }
  return s;
}

#ifdef LDV_BENCH_AUDIO_SIM
struct Target {
  std::string label;
  int surface_id = 0;
  std::vector<Eigen::Vector3d> candidates_world;  // aim points to try, best first
};

// Points on a surface to aim at, nearest its centre first: a grid on a quad, or on a box's face
// towards the LDV (-Z).
std::vector<Eigen::Vector3d> aim_candidates(const sim::SurfaceSpec& s) {
  std::vector<Eigen::Vector3d> pts;
  Eigen::Vector3d centre;
  for (int i = 1; i < 10; ++i)
    for (int j = 1; j < 10; ++j) {
      const double a = double(i) / 10.0, b = double(j) / 10.0;
      if (s.shape == sim::ShapeKind::quad) {
        pts.push_back(s.corner_world + a * s.edge_u_world + b * s.edge_v_world);
      } else {
        const Eigen::Vector3d h = s.box_half_extents_m;
        const Eigen::Vector3d local((2 * a - 1) * h.x(), (2 * b - 1) * h.y(), -h.z());
        pts.push_back(s.box_center_world + s.box_rotation * local);
      }
    }
  centre = pts[40];
  std::stable_sort(pts.begin(), pts.end(), [&](const auto& x, const auto& y) {
    return (x - centre).norm() < (y - centre).norm();
  });
  return pts;
}

// The first candidate whose beam lands on the surface during the whole capture (people walk
// through beams; nearer objects occlude), as PTU angles; empty if none does.
std::optional<geom::PanTilt> aim(const sim::World& world, const Target& t, double t0_s,
                                 double duration_s, Eigen::Vector3d* point_out = nullptr) {
  for (const Eigen::Vector3d& p : t.candidates_world) {
    const auto pt =
        geom::point_beam_at(world.rig_extrinsics(), world.world_from_ldv().inverse() * p);
    if (!pt) continue;
    bool ok = true;
    for (double tt = t0_s; tt <= t0_s + duration_s && ok; tt += 0.25) {
      const sim::BeamHit h = world.trace_beam(pt->ptu.pan_rad, pt->ptu.tilt_rad, tt);
      ok = h.hit && h.surface_id == t.surface_id;
    }
    if (ok) {
      if (point_out) *point_out = p;
      return pt->ptu;
    }
  }
  return std::nullopt;
}

struct Capture {
  bool ok = false;
  std::string error;
  std::vector<double> velocity, clean;
  double level = 0.0, distance_m = 0.0, t0_s = 0.0;
  int hit_surface = -1;
};

// Aims the simulated PTU at the target, focuses at the true best step (focusing is not this
// benchmark's subject), and captures capture_s of velocity plus the clean pressure at the spot.
// quiet: the same capture with the LDV's noise floor, ADC noise, spikes and dropouts switched off
// (a diagnostic twin: how strong the speech itself is in the velocity).
Capture capture(const sim::Scene& scene, const Target& target, const Options& o, bool quiet) {
  Capture c;
  auto clock = std::make_shared<FastClock>();
  auto world = std::make_shared<sim::World>(scene, o.seed);
  DeviceSet devs = sim::make_sim_devices(world, clock, o.seed);
  if (quiet) {
    sim::LevelModelParams params = sim::LevelModelParams::from_scene(scene);
    params.noise_floor_full_level_m_s_rthz = 0.0;
    params.decoder_noise_m_s_rthz_per_range = 0.0;
    params.adc_noise_v_rthz = 0.0;
    params.spike_rate_at_zero_level_hz = 0.0;
    params.moving_events_per_diameter = 0.0;
    devs.ldv = sim::make_sim_vibrometer(world, clock, o.seed, params);
    devs.velocity = sim::make_sim_velocity_source(world, clock, devs.ldv, o.seed);
  }
  // The slew and focusing take a few seconds; check the beam over the capture window after them.
  auto pt = aim(*world, target, 0.0, o.capture_s + 10.0);
  if (!pt) {
    c.error = "no aim point on " + target.label + " keeps the beam on it (occluded)";
    return c;
  }
  if (Status s = devs.ptu->move_to(pt->pan_rad, pt->tilt_rad); !s.ok()) {
    c.error = s.to_string();
    return c;
  }
  (void)devs.ptu->await_motion(20.0);
  auto truth = sim::ldv_truth(*devs.ldv);
  if (!truth || !truth->hit.hit) {
    c.error = "beam hits nothing at " + target.label;
    return c;
  }
  c.hit_surface = truth->hit.surface_id;
  (void)devs.ldv->set_velocity_range(1.0);
  (void)devs.ldv->set_focus_step(int(std::lround(truth->best_focus_step)));
  truth = sim::ldv_truth(*devs.ldv);
  if (!truth) {
    c.error = "no simulator truth after focusing";
    return c;
  }
  c.level = truth->true_level;
  c.distance_m = truth->distance_m;
  // Start at device time 0 of the talk schedule if the aiming took less; else now.
  c.t0_s = clock->now_s();
  const std::size_t frames = std::size_t(o.capture_s * kInRate);
  c.velocity.reserve(frames);
  double t_first = -1.0;
  while (c.velocity.size() < frames) {
    auto b = devs.velocity->read(o.block_frames, 2.0);
    if (!b) {
      c.error = b.status().to_string();
      return c;
    }
    if (t_first < 0.0) t_first = b->start_time_s;
    for (float v : b->volts)
      c.velocity.push_back(double(v) * truth->velocity_range_mm_s_per_v / 1000.0);
  }
  c.velocity.resize(frames);
  c.clean = to_double(sim::clean_speech_pa_at(*world, scene.people.front().id,
                                              truth->hit.point_world, t_first, frames, kInRate));
  c.t0_s = t_first;
  c.ok = c.clean.size() == frames;
  if (!c.ok) c.error = "no clean speech from the simulator";
  return c;
}
#endif

int run(const Options& o, const ldv::cli::Context& ctx) {
  ldv::cli::BenchReport r;
  r.bench = "audio";
  std::ostringstream text;
  char line[512];
  if (!o.save_dir.empty()) std::filesystem::create_directories(o.save_dir);
  auto prefix = [&](const std::string& name) {
    return o.save_dir.empty() ? std::string()
                              : (std::filesystem::path(o.save_dir) / name).string() + "_";
  };
  auto row = [&](const std::string& label, const Evaluation& e) {
    std::snprintf(line, sizeof line,
                  "  %-26s STOI raw %.3f  band-pass %.3f  +despike %.3f  enhanced %.3f | segSNR dB "
                  "%6.2f %6.2f %6.2f | LSD dB %5.2f %5.2f | spikes %llu\n",
                  label.c_str(), e.raw.stoi, e.bandpass.stoi, e.bandpass_despiked.stoi,
                  e.enhanced.stoi, e.raw.segsnr_db, e.bandpass.segsnr_db, e.enhanced.segsnr_db,
                  e.bandpass.lsd_db, e.enhanced.lsd_db, (unsigned long long)e.spikes_repaired);
    text << line;
  };
  auto eval_json = [](const Evaluation& e) {
    return nlohmann::json{{"raw", to_json(e.raw)},
                          {"bandpass", to_json(e.bandpass)},
                          {"bandpass_despiked", to_json(e.bandpass_despiked)},
                          {"enhanced", to_json(e.enhanced)},
                          {"spikes_repaired", e.spikes_repaired}};
  };

  std::vector<double> best_velocity;
  double best_stoi = -1.0, best_gain = NAN, best_segsnr = NAN;
  std::string best_label;

#ifdef LDV_BENCH_AUDIO_SIM
  text << "Simulated corridor (" << o.capture_s << " s captured per surface, seed " << o.seed
       << "; clean reference = the simulator's speech pressure at the spot):\n";
  sim::Scene scene = sim::load_scene(std::filesystem::path(LDV_SOURCE_DIR) / "assets" / "scenes" /
                                     "corridor.json");
  if (!o.phrase.empty() && !scene.people.empty())
    scene.people.front().speech_file = "speech/" + o.phrase + ".wav";
  text << "Speaker's phrase: " << (scene.people.empty() ? "-" : scene.people.front().speech_file)
       << "\n";
  std::vector<Target> targets;
  if (const sim::SurfaceSpec* box = scene.surface(9))
    targets.push_back({"metal box (L3)", 9, aim_candidates(*box)});
  if (const sim::SurfaceSpec* wall = scene.surface(1))
    targets.push_back({"end wall (L1)", 1, aim_candidates(*wall)});
  bool has_retro = false;
  for (const auto& sf : scene.surfaces)
    if (sf.optics.retro_reflective) {
      has_retro = true;
      targets.push_back({sf.name, sf.id, aim_candidates(sf)});
      break;
    }
  if (!has_retro && o.retro_tape && scene.surface(1)) {
    // The corridor file has no retro tape: stick a 10 cm patch on the end wall where the beam can
    // reach it, as the paper's operators did. Its optics are NOTES 5's retro tape (q*D ~ 186 m);
    // it moves with the wall (the wall's modes and mobility), so only the light return changes.
    const sim::World probe(scene, o.seed);
    Eigen::Vector3d p;
    if (aim(probe, targets.back(), 0.0, o.capture_s + 10.0, &p)) {
      sim::SurfaceSpec tape = *scene.surface(1);
      tape.id = 900;
      tape.name = "retro tape on end wall";
      tape.corner_world = p + Eigen::Vector3d(-0.05, 0.05, -0.005);
      tape.edge_u_world = {0.1, 0.0, 0.0};
      tape.edge_v_world = {0.0, -0.1, 0.0};
      tape.optics.retro_reflective = true;
      tape.optics.return_q_times_distance_m = 186.0;
      scene.surfaces.push_back(tape);
      targets.push_back({"retro tape on end wall", 900, aim_candidates(tape)});
    }
  }
  nlohmann::json surfaces = nlohmann::json::array();
  for (const Target& t : targets) {
    Capture c = capture(scene, t, o, false);
    if (!c.ok) {
      text << "  " << t.label << ": " << c.error << "\n";
      surfaces.push_back({{"surface", t.label}, {"error", c.error}});
      continue;
    }
    std::string slug = t.label.substr(0, t.label.find(' '));
    const Evaluation e = evaluate(c.clean, c.velocity, o.block_frames, prefix("sim_" + slug));
    // Speech and noise in the velocity, for the record (from the truth: not used by the pipeline).
    double ev = 0.0;
    for (double v : c.velocity) ev += v * v;
    std::snprintf(line, sizeof line,
                  "  %-26s level %.1f, D %.2f m, hit surface %d, velocity RMS %.3g um/s\n",
                  t.label.c_str(), c.level, c.distance_m, c.hit_surface,
                  1e6 * std::sqrt(ev / double(c.velocity.size())));
    text << line;
    row(t.label, e);
    // Speech-band SNR of the velocity from the quiet twin: P(speech) / (P(all) - P(speech)).
    double band_snr_db = NAN;
    if (Capture q = capture(scene, t, o, true); q.ok) {
      auto band_power = [&](const std::vector<double>& v) {
        const Processed b = run_pipeline(variant("bandpass", kProcRate), v, o.block_frames);
        double acc = 0.0;
        for (double x : b.out) acc += x * x;
        return acc / double(std::max<std::size_t>(1, b.out.size()));
      };
      const double ps = band_power(q.velocity), pa = band_power(c.velocity);
      band_snr_db = 10.0 * std::log10(ps / std::max(pa - ps, 1e-300));
      std::snprintf(line, sizeof line,
                    "  %-26s speech alone (quiet twin): %.3g um/s RMS in 100-4000 Hz; band SNR "
                    "%.1f dB\n",
                    t.label.c_str(), 1e6 * std::sqrt(ps), band_snr_db);
      text << line;
    }
    nlohmann::json j = eval_json(e);
    j["band_snr_db_from_quiet_twin"] = band_snr_db;
    j["surface"] = t.label;
    j["level"] = c.level;
    j["distance_m"] = c.distance_m;
    j["hit_surface_id"] = c.hit_surface;
    j["velocity_rms_um_s"] = 1e6 * std::sqrt(ev / double(c.velocity.size()));
    surfaces.push_back(j);
    if (e.enhanced.stoi > best_stoi) {
      best_stoi = e.enhanced.stoi;
      best_gain = e.enhanced.stoi - e.bandpass.stoi;
      best_segsnr = e.enhanced.segsnr_db;
      best_label = t.label;
      best_velocity = c.velocity;
    }
  }
  r.details["surfaces"] = surfaces;
  r.details["retro_tape_added_by_bench"] = !has_retro && o.retro_tape;
#else
  text << "ldv_sim is not in this build: simulator figures are missing (synthetic control only).\n";
#endif

  // Synthetic control.
  const std::vector<double> phrases = load_phrases();
  nlohmann::json synth = nlohmann::json::array();
  if (!phrases.empty()) {
    text
        << "\nSynthetic control (espeak-ng phrases as 1 um/s of velocity, white noise at the given "
           "SNR in 100-4000 Hz, speckle-like spikes):\n";
    for (double snr : {10.0, 0.0, -5.0}) {
      const Synthetic s = make_synthetic(phrases, snr, o.seed);
      const Evaluation e = evaluate(s.clean48, s.velocity48, o.block_frames,
                                    prefix("synthetic_" + std::to_string(int(snr)) + "dB"));
      char label[64];
      std::snprintf(label, sizeof label, "band SNR %+.0f dB", snr);
      row(label, e);
      nlohmann::json j = eval_json(e);
      j["band_snr_db"] = snr;
      synth.push_back(j);
      if (best_velocity.empty() && snr == 0.0) best_velocity = s.velocity48;
    }
  }
  r.details["synthetic_control"] = synth;

  // Latency, CPU and underruns on the best surface's velocity (or the synthetic control's).
  if (best_velocity.empty()) best_velocity.assign(std::size_t(10 * kInRate), 0.0);
  const Processed p48 = run_pipeline(variant("full", 48000), best_velocity, o.block_frames);
  const double audio_s = double(best_velocity.size()) / kInRate;
  const double block_s = double(o.block_frames) / kInRate;
  // Velocity in to audio out: the block's own duration (its first sample waits for its last), the
  // pipeline's delay, and one block's compute (99th percentile of thread CPU time).
  const double latency_ms = 1e3 * (block_s + p48.latency_s + p48.p99_block_cpu_s);
  // Measured delay of the enhanced output against the clean input on the synthetic control.
  double measured_delay_ms = NAN;
  if (!phrases.empty()) {
    const Synthetic s = make_synthetic(phrases, 10.0, o.seed);
    VoicePipeline p(variant("full", kProcRate));
    std::vector<float> out;
    for (std::size_t i = 0; i < s.velocity48.size(); i += o.block_frames)
      p.process_velocity(std::span<const double>(s.velocity48)
                             .subspan(i, std::min(o.block_frames, s.velocity48.size() - i)),
                         out);
    const std::vector<double> clean16 = resample(s.clean48, kInRate, kProcRate);
    const long d = estimate_delay_samples(clean16, to_double(out), 1600);
    measured_delay_ms = 1e3 * double(d) / kProcRate;
  }
  const UnderrunRun ur = underrun_run(best_velocity, o.underrun_minutes, o.block_frames);

  std::snprintf(line, sizeof line,
                "\nLatency: block %.1f ms + pipeline delay %.1f ms (measured by cross-correlation: "
                "%.1f ms) + block compute %.2f ms (p99 CPU; worst wall %.2f ms on this host) = "
                "%.1f ms\n",
                1e3 * block_s, 1e3 * p48.latency_s, measured_delay_ms, 1e3 * p48.p99_block_cpu_s,
                1e3 * p48.max_block_s, latency_ms);
  text << line;
  std::snprintf(line, sizeof line,
                "CPU at 48 kHz out: %.3f s for %.1f s of audio = %.2f %% of one core\n", p48.cpu_s,
                audio_s, 100.0 * p48.cpu_s / audio_s);
  text << line;
  std::snprintf(
      line, sizeof line,
      "Underrun run: %.1f min of device time (FastClock; each block's measured compute is "
      "spent on the clock before its audio reaches a null sink primed with two blocks): "
      "%llu underruns charging thread CPU time (mean %.3f ms, max %.3f ms per block); "
      "%llu charging wall time (max %.2f ms; host shared with other builds)\n",
      ur.audio_s / 60.0, (unsigned long long)ur.underruns, ur.mean_block_ms, ur.max_block_ms,
      (unsigned long long)ur.underruns_wall, ur.max_block_wall_ms);
  text << line;
  if (!best_label.empty()) text << "Best surface: " << best_label << "\n";

  r.metric("stoi_best_surface", best_stoi < 0.0 ? NAN : best_stoi);
  r.metric("stoi_gain_over_bandpass", best_gain);
  r.metric("segsnr_db_best_surface", best_segsnr);
  r.metric("block_latency_ms", latency_ms);
  r.metric("cpu_fraction_of_one_core", p48.cpu_s / audio_s);
  r.metric("underruns_10min", double(ur.underruns));
  r.target("stoi_best_surface", ">= 0.80");
  r.target("stoi_gain_over_bandpass", ">= 0.05");
  r.target("block_latency_ms", "<= 40");
  r.target("cpu_fraction_of_one_core", "< 0.10");
  r.target("underruns_10min", "== 0");
  r.details["best_surface"] = best_label;
  r.details["phrase"] = o.phrase.empty() ? std::string("scene default") : o.phrase;
  r.details["latency"] = {{"block_ms", 1e3 * block_s},
                          {"pipeline_delay_ms", 1e3 * p48.latency_s},
                          {"measured_delay_ms", measured_delay_ms},
                          {"p99_block_cpu_ms", 1e3 * p48.p99_block_cpu_s},
                          {"sink_slack_ms", 1e3 * block_s},
                          {"to_loudspeaker_ms_with_sink_slack", latency_ms + 1e3 * block_s},
                          {"worst_block_wall_ms", 1e3 * p48.max_block_s}};
  r.details["underrun_run"] = {
      {"device_minutes", ur.audio_s / 60.0},
      {"method",
       "FastClock; each block's thread CPU time spent on the clock before the sink write; "
       "NullSink primed with two blocks"},
      {"mean_block_cpu_ms", ur.mean_block_ms},
      {"max_block_cpu_ms", ur.max_block_ms},
      {"max_block_wall_ms", ur.max_block_wall_ms},
      {"underruns_charging_wall_time", ur.underruns_wall},
      {"cpu_s", ur.cpu_s}};
  r.text = text.str();
  return r.print(ctx);
}

LDV_REGISTER_COMMAND(bench, "audio",
                     "Voice pipeline: STOI/segSNR of raw, band-passed and enhanced audio on the "
                     "corridor's surfaces; latency, CPU, underruns",
                     [](CLI::App& sub) -> ldv::cli::Runner {
                       auto o = std::make_shared<Options>();
                       sub.add_option("--seed", o->seed, "Simulator seed");
                       sub.add_option("--capture-s", o->capture_s, "Seconds captured per surface")
                           ->check(CLI::Range(5.0, 120.0));
                       sub.add_option("--underrun-minutes", o->underrun_minutes,
                                      "Device minutes of the underrun run")
                           ->check(CLI::Range(0.1, 60.0));
                       sub.add_option("--block-frames", o->block_frames, "Block size at 48 kHz")
                           ->check(CLI::Range(48, 4800));
                       sub.add_flag("!--no-retro-tape", o->retro_tape,
                                    "Do not add a retro-tape patch when the scene has none");
                       sub.add_option("--phrase", o->phrase,
                                      "Phrase the corridor's speaker says (default: the scene's, "
                                      "phrase_a; the pipeline was tuned on phrase_b)")
                           ->check(CLI::IsMember({"phrase_a", "phrase_b", "phrase_c", "phrase_d"}));
                       sub.add_option("--save-dir", o->save_dir,
                                      "Write WAVs of every variant here");
                       return [o](const ldv::cli::Context& ctx) { return run(*o, ctx); };
                     });

}  // namespace
#endif
