#include "ldv/control/focus.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>

namespace ldv::control {

// Also reports the fitted width (sigma in steps).
std::optional<double> fit_peak(const std::vector<FocusSample>& samples, int full_scale,
                               double* sigma_steps);

namespace {

// Reads levels at focus steps, once per step, recording every sample and the first error.
class LevelReader {
 public:
  LevelReader(Vibrometer& ldv, std::stop_token stop, FocusOutcome& out, FocusRange range)
      : ldv_(ldv), stop_(std::move(stop)), out_(out), range_(range) {}

  bool failed() const { return !error_.ok(); }
  bool ok_to_continue() {
    if (failed()) return false;
    if (stop_.stop_requested()) {
      error_ = Status(StatusCode::cancelled, "focus cancelled");
      return false;
    }
    return true;
  }
  bool fail_with(Status s) {
    error_ = std::move(s);
    return false;
  }
  void set_position(int step) { at_ = step; }
  const Status& error() const { return error_; }
  int clamp(double step) const {
    return std::clamp(static_cast<int>(std::lround(step)), range_.min_step, range_.max_step);
  }
  const std::map<int, int>& cache() const { return cache_; }

  // Reads per new step from now on (a weak return is averaged over two reads: a read costs one
  // serial round trip, a new step a motor move and the lens settling on top).
  void set_repeats(int n) { repeats_ = std::max(1, n); }

  // Level at `step` (cached; the rounded mean of the reads taken there). Empty after a failure
  // or a stop request.
  std::optional<int> read(int step) {
    step = clamp(step);
    if (auto it = cache_.find(step); it != cache_.end()) return it->second;
    if (!move(step)) return std::nullopt;
    for (int i = 0; i < repeats_; ++i)
      if (!read_here()) return std::nullopt;
    return cache_[step];
  }

  // One more read where the motor stands (after a switch to repeated reads).
  bool read_again() { return at_ >= 0 && read_here(); }

  // Every raw read within `radius` steps of `step` (repeated reads kept apart for the fit).
  std::vector<FocusSample> raw_near(int step, int radius) const {
    std::vector<FocusSample> v;
    for (const auto& smp : out_.samples)
      if (std::abs(smp.step - step) <= radius) v.push_back(smp);
    return v;
  }

  // Leaves the motor at `step` (no read).
  bool move(int step) {
    if (failed()) return false;
    if (stop_.stop_requested()) {
      error_ = Status(StatusCode::cancelled, "focus cancelled");
      return false;
    }
    if (step == at_) return true;
    if (Status s = ldv_.set_focus_step(step); !s.ok()) {
      error_ = s;
      return false;
    }
    at_ = step;
    return true;
  }

  // Best cached sample; ties resolved towards the middle of the tied run.
  std::pair<int, int> best() const {
    int best_level = -1;
    for (const auto& [s, l] : cache_) best_level = std::max(best_level, l);
    std::vector<int> tied;
    for (const auto& [s, l] : cache_)
      if (l == best_level) tied.push_back(s);
    if (tied.empty()) return {range_.min_step, 0};
    return {tied[tied.size() / 2], best_level};
  }

 private:
  Vibrometer& ldv_;
  std::stop_token stop_;
  FocusOutcome& out_;
  FocusRange range_;
  std::map<int, int> cache_;
  bool read_here() {
    auto level = ldv_.signal_level();
    if (!level) {
      error_ = level.status();
      return false;
    }
    ++out_.level_reads;
    out_.samples.push_back({at_, *level});
    auto& [sum, n] = sums_[at_];
    sum += *level;
    ++n;
    cache_[at_] = static_cast<int>(std::lround(double(sum) / n));
    return true;
  }

  Status error_;
  int at_ = -1;
  int repeats_ = 1;
  std::map<int, std::pair<int, int>> sums_;  // step -> (sum of reads, reads)
};

struct DeviceInfo {
  FocusRange range;
  int full_scale = 512;
};

// Reads the focus range and level full scale (GetDevInfo on the real device) once per device.
class DeviceInfoCache {
 public:
  Result<DeviceInfo> get(Vibrometer& ldv) {
    if (device_ == &ldv) return info_;
    auto range = ldv.focus_range();
    if (!range) return range.status();
    auto fs = ldv.signal_level_full_scale();
    if (!fs) return fs.status();
    info_ = {*range, *fs};
    device_ = &ldv;
    return info_;
  }

 private:
  const Vibrometer* device_ = nullptr;
  DeviceInfo info_;
};

// Every strategy is run through this base so that device time and commands are charged the same
// way whatever path the strategy takes. (A scope guard filling them from its destructor lost them
// whenever the strategy returned a copy of its outcome: session 1's 0 s / 0 commands.)
class MeasuredFocuser : public Focuser {
 public:
  FocusOutcome focus(Vibrometer& ldv, Clock& clock, const FocusRequest& request,
                     std::stop_token stop) final {
    const double t0 = clock.now_s();
    const std::uint64_t c0 = ldv.commands_sent();
    FocusOutcome out = run(ldv, clock, request, std::move(stop));
    out.device_time_s = clock.now_s() - t0;
    out.commands = ldv.commands_sent() - c0;
    return out;
  }

 protected:
  virtual FocusOutcome run(Vibrometer& ldv, Clock& clock, const FocusRequest& request,
                           std::stop_token stop) = 0;
};

Result<DeviceInfo> device_info(Vibrometer& ldv, const FocusRequest& req, DeviceInfoCache& cache) {
  if (req.range && req.full_scale) return DeviceInfo{*req.range, *req.full_scale};
  return cache.get(ldv);
}

std::optional<int> predicted_step(const FocusRequest& req, const FocusRange& range) {
  if (!req.distance_m || !std::isfinite(*req.distance_m)) return std::nullopt;
  const double s = req.law.step_for_distance(*req.distance_m);
  if (!std::isfinite(s)) return std::nullopt;
  return std::clamp(static_cast<int>(std::lround(s)), range.min_step, range.max_step);
}

// Eq. 14 expressed through the error bar: s = |dS/dD| * dD.
double eq14_offset_steps(const FocusRequest& req) {
  if (!req.distance_m) return 0.0;
  const double slope = std::abs(req.law.dstep_ddistance(*req.distance_m));
  return std::isfinite(slope) ? slope * req.distance_error_m : 0.0;
}

bool finish(LevelReader& reader, FocusOutcome& out, int step) {
  auto level = reader.read(step);
  if (!level || !reader.move(step)) {
    out.status = reader.error();
    return false;
  }
  out.step = step;
  out.level = *level;
  out.status = Status::ok_status();
  return true;
}

// ---------------------------------------------------------------------------------------------
class BuiltinFocuser final : public MeasuredFocuser {
 public:
  explicit BuiltinFocuser(BuiltinFocusOptions o) : o_(o) {}
  std::string name() const override { return "builtin"; }

  FocusOutcome run(Vibrometer& ldv, Clock& clock, const FocusRequest& req,
                   std::stop_token stop) override {
    FocusOutcome out;
    if (auto info = device_info(ldv, req, info_); info)
      out.predicted_step = predicted_step(req, info->range).value_or(-1);
    if (Status s = ldv.start_autofocus(o_.span); !s.ok()) {
      out.status = s;
      return out;
    }
    const double deadline = clock.now_s() + o_.timeout_s;
    for (;;) {
      if (!clock.sleep_for(o_.poll_period_s, stop)) {
        out.status = Status(StatusCode::cancelled, "builtin autofocus cancelled");
        return out;
      }
      auto st = ldv.autofocus_status();
      if (!st) {
        out.status = st.status();
        return out;
      }
      if (st->state == AutofocusState::found) break;
      if (st->state == AutofocusState::failed) {
        out.status = Status(StatusCode::device_error, "device autofocus reported failure");
        break;
      }
      if (clock.now_s() > deadline) {
        out.status = Status(StatusCode::timeout, "device autofocus did not finish in time");
        return out;
      }
    }
    auto step = ldv.focus_step();
    auto level = ldv.signal_level();
    if (!step || !level) {
      out.status = step ? level.status() : step.status();
      return out;
    }
    out.step = *step;
    out.level = *level;
    out.level_reads = 1;
    out.samples.push_back({*step, *level});
    out.path = "device autofocus";
    return out;
  }

 private:
  BuiltinFocusOptions o_;
  DeviceInfoCache info_;
};

// ---------------------------------------------------------------------------------------------
class PaperFocuser final : public MeasuredFocuser {
 public:
  explicit PaperFocuser(PaperFocusOptions o) : o_(o) {}
  std::string name() const override { return "paper"; }

  FocusOutcome run(Vibrometer& ldv, Clock& /*clock*/, const FocusRequest& req,
                   std::stop_token stop) override {
    FocusOutcome out;
    auto info = device_info(ldv, req, info_);
    if (!info) {
      out.status = info.status();
      return out;
    }
    const auto s0 = predicted_step(req, info->range);
    if (!s0) {
      out.status = Status(StatusCode::invalid_argument,
                          "paper focus needs a triangulated distance (eq. 13)");
      return out;
    }
    out.predicted_step = *s0;
    LevelReader reader(ldv, stop, out, info->range);
    const double s = std::max(eq14_offset_steps(req), o_.min_half_range);
    const int n = std::max(2, o_.coarse_points);
    for (int i = 0; i < n; ++i) {
      if (!reader.read(reader.clamp(*s0 - s + 2.0 * s * i / (n - 1)))) {
        out.status = reader.error();
        return out;
      }
    }
    const int coarse_best = reader.best().first;
    for (int st = coarse_best - o_.fine_half_window; st <= coarse_best + o_.fine_half_window;
         ++st) {
      if (!reader.read(st)) {
        out.status = reader.error();
        return out;
      }
    }
    out.path = "coarse " + std::to_string(n) + " over +-" + std::to_string(std::lround(s)) +
               ", fine +-" + std::to_string(o_.fine_half_window);
    finish(reader, out, reader.best().first);
    return out;
  }

 private:
  PaperFocusOptions o_;
  DeviceInfoCache info_;
};

// ---------------------------------------------------------------------------------------------
class FastFocuser final : public MeasuredFocuser {
 public:
  explicit FastFocuser(FastFocusOptions o) : o_(o), sigma_steps_(o.peak_sigma_steps) {}
  std::string name() const override { return "fast"; }

  FocusOutcome run(Vibrometer& ldv, Clock& clock, const FocusRequest& req,
                   std::stop_token stop) override {
    FocusOutcome out;
    auto info = device_info(ldv, req, info_);
    if (!info) {
      out.status = info.status();
      return out;
    }
    const FocusRange range = info->range;
    const int fs = info->full_scale;
    LevelReader reader(ldv, stop, out, range);
    const int d = std::max(2, o_.probe_spacing);
    const auto s0 = predicted_step(req, range);
    out.predicted_step = s0.value_or(-1);
    std::vector<std::string> path;
    auto fail = [&] {
      out.status = reader.error();
      return out;
    };

    if (!s0) {
      // No distance: the device's own sweep over the whole range, then the same refinement.
      if (!device_sweep(ldv, clock, reader, range.min_step, range.max_step, stop)) return fail();
      path.push_back("no distance: device sweep");
    } else {
      double model_error = req.model_error_steps;
      int centre = *s0;
      std::optional<FocusResidualTable::Prediction> table;
      if (req.residuals && req.distance_m) table = req.residuals->at(*req.distance_m);
      if (table) {
        centre = reader.clamp(*s0 + table->residual_steps);
        model_error = table->error_steps;
        path.push_back("calibrated residual " +
                       std::to_string(static_cast<int>(std::lround(table->residual_steps))));
      }
      if (!table && req.memory && req.distance_m) {
        if (auto r = req.memory->residual_at(*req.distance_m)) {
          centre = reader.clamp(*s0 + *r);
          model_error = std::min(model_error, 6.0);
          path.push_back("memory " + std::to_string(static_cast<int>(std::lround(*r))));
        }
      }
      const double sigma = std::hypot(eq14_offset_steps(req), model_error);
      const int half =
          std::max(o_.min_half_window, static_cast<int>(std::ceil(o_.window_sigmas * sigma)));
      // Three probes; then climb while the best read is at an edge (the Lorentzian tail of the
      // peak points the way on retro tape and at short range).
      auto first = reader.read(centre);
      if (!first) return fail();
      if (*first < o_.repeat_below_level) {
        reader.set_repeats(2);
        if (!reader.read_again()) return fail();
      }
      for (int st : {centre - d, centre + d})
        if (!reader.read(st)) return fail();
      int climbs = 0;
      auto climb = [&] {
        for (;;) {
          const auto [b, bl] = reader.best();
          const auto& c = reader.cache();
          const bool at_lo = c.begin()->first == b && b > range.min_step;
          const bool at_hi = c.rbegin()->first == b && b < range.max_step;
          if ((!at_lo && !at_hi) || flat(reader, fs)) return true;
          // A best read at the edge need not mean the peak lies beyond it: when a fit through
          // the reads puts the vertex inside them, the peak is bracketed already.
          if (bl < fs) {
            const auto v = fit_peak(reader.raw_near(b, 2 * d), fs, nullptr);
            if (v && (at_hi ? *v <= b - 1.0 : *v >= b + 1.0)) return true;
          }
          const int next = at_lo ? b - d : b + d;
          if (std::abs(next - centre) > half + d) return true;
          const auto l = reader.read(next);
          if (!l) return false;
          if (*l >= o_.repeat_below_level) reader.set_repeats(1);  // a strong return after all
          ++climbs;
        }
      };
      if (!climb()) return fail();
      if (req.worth_level > 0) {
        // Hypothesis-and-test: no return near the prediction, or a bracketed peak well below a
        // surface already measured, cannot win; the wider sweeps and the refinement are skipped.
        const auto [b, bl] = reader.best();
        const bool none = flat(reader, fs);
        if (none || bl < o_.worth_ratio * req.worth_level) {
          path.push_back(none ? "no return near the prediction" : "below the best so far");
          out.path = join(path);
          out.below_worth = true;
          finish(reader, out, b);
          return out;
        }
      }
      // Secondary peaks lie at least secondary_separation_steps from the main one. If the peak
      // found is off-centre, the main one could still hide in the part of the window that far
      // from it: look there (usually nothing to look at when the prediction was good).
      if (!flat(reader, fs)) {
        const auto [b, bl] = reader.best();
        const int sep = o_.secondary_separation_steps;
        for (auto [z0, z1] :
             {std::pair{centre - half, b - sep}, std::pair{b + sep, centre + half}}) {
          if (z1 - z0 < 3) continue;
          bool higher = false;
          for (int st = z0 + std::min(4, (z1 - z0) / 2); st <= z1; st += 8) {
            auto l = reader.read(st);
            if (!l) return fail();
            if (*l > bl) higher = true;
          }
          if (higher) {
            const int nb = reader.best().first;
            if (!reader.read(nb - d) || !reader.read(nb + d) || !climb()) return fail();
            path.push_back("secondary peak skipped");
            break;
          }
          path.push_back("checked for a higher peak");
        }
      }
      if (climbs) path.push_back("climb " + std::to_string(climbs));
      if (flat(reader, fs)) {
        // No peak in sight: the device sweeps the window (finer and cheaper than reads), then
        // wider, then the whole range.
        bool found = false;
        for (int widen : {1, 3}) {
          const int lo = reader.clamp(centre - widen * half),
                    hi = reader.clamp(centre + widen * half);
          if (!device_sweep(ldv, clock, reader, lo, hi, stop)) {
            if (reader.error().code() == StatusCode::cancelled) return fail();
            continue;
          }
          path.push_back("device sweep +-" + std::to_string(widen * half));
          if (!flat(reader, fs)) {
            found = true;
            break;
          }
        }
        if (!found && req.allow_full_range_sweep) {
          if (!device_sweep(ldv, clock, reader, range.min_step, range.max_step, stop) &&
              reader.error().code() == StatusCode::cancelled)
            return fail();
          path.push_back("device sweep full range");
        }
      }
    }
    if (reader.failed() && reader.error().code() == StatusCode::cancelled) return fail();
    if (flat(reader, fs)) {
      out.path = join(path) + "; flat";
      finish(reader, out, reader.best().first);
      if (out.status.ok())
        out.status = Status(StatusCode::device_error, "no focus peak found (no return?)");
      return out;
    }
    const int chosen = refine(reader, fs, d, path);
    if (reader.failed()) return fail();
    out.path = join(path);
    finish(reader, out, chosen);
    return out;
  }

 private:
  bool flat(const LevelReader& reader, int fs) const {
    int mx = 0, mn = fs;
    for (const auto& [s, l] : reader.cache()) {
      mx = std::max(mx, l);
      mn = std::min(mn, l);
    }
    // A saturated read is a peak seen from inside (retro tape up close), not a flat curve.
    if (mx >= fs) return false;
    // A single read (the device sweep's result) shows no contrast yet: only its level can say.
    if (reader.cache().size() < 2) return mx <= o_.noise_floor_level;
    // Contrast in collected light q, not in level: near saturation a 450 / 509 pair is a clear
    // peak (q 2.1 / 5.1) though the levels differ by 13 %.
    return mx <= o_.noise_floor_level ||
           level_to_q(mx, fs) < o_.flat_contrast * level_to_q(std::max(mn, 1), fs);
  }

  // The device's own search over [lo, hi]; its result is read once and cached.
  bool device_sweep(Vibrometer& ldv, Clock& clock, LevelReader& reader, int lo, int hi,
                    std::stop_token stop) {
    if (!reader.ok_to_continue()) return false;
    if (Status s = ldv.start_autofocus_area(lo, hi); !s.ok()) return reader.fail_with(s);
    const double expected = (hi - lo) * o_.device_sweep_s_per_step;
    if (!clock.sleep_for(expected + 0.03, stop))
      return reader.fail_with(Status(StatusCode::cancelled, "focus cancelled"));
    const double deadline = clock.now_s() + 3.0 * expected + 2.0;
    for (;;) {
      auto st = ldv.autofocus_status();
      if (!st) return reader.fail_with(st.status());
      if (st->state == AutofocusState::found) break;
      if (st->state == AutofocusState::failed) return false;
      if (clock.now_s() > deadline)
        return reader.fail_with(Status(StatusCode::timeout, "device focus sweep timed out"));
      if (!clock.sleep_for(0.02, stop))
        return reader.fail_with(Status(StatusCode::cancelled, "focus cancelled"));
    }
    auto step = ldv.focus_step();
    if (!step) return reader.fail_with(step.status());
    reader.set_position(*step);
    return reader.read(*step).has_value();
  }

  // Fit around the best read: 3-point Gaussian in ln q, or the two flanks of a saturated top with
  // the learned peak width; one confirming read at the fitted step.
  int refine(LevelReader& reader, int fs, int d, std::vector<std::string>& path) {
    auto [b, bl] = reader.best();
    auto neighbour = [&](int dir) -> std::optional<std::pair<int, int>> {
      const auto& c = reader.cache();
      if (dir < 0) {
        auto it = c.lower_bound(b);
        if (it == c.begin()) return std::nullopt;
        --it;
        if (b - it->first > 2 * d) return std::nullopt;
        return *it;
      }
      auto it = c.upper_bound(b);
      if (it == c.end() || it->first - b > 2 * d) return std::nullopt;
      return *it;
    };
    // Make sure both sides of the best read are sampled (a device sweep leaves only its result).
    for (int dir : {-1, +1}) {
      if (!neighbour(dir) && !reader.read(b + dir * (d / 2 + 1))) return b;
    }
    std::tie(b, bl) = reader.best();
    std::optional<double> fit;
    if (bl < fs) {
      auto fit_near = [&](double* sigma) { return fit_peak(reader.raw_near(b, 2 * d), fs, sigma); };
      double sigma = 0;
      fit = fit_near(&sigma);
      if (!fit) {
        // The probes straddle the peak too unevenly for a fit (a far flank lost in the read
        // noise of a weak return): two reads half a spacing either side of the best one.
        const int h = std::max(2, d / 2);
        if (!reader.read(b - h) || !reader.read(b + h)) return b;
        std::tie(b, bl) = reader.best();
        fit = fit_near(&sigma);
        if (fit) path.push_back("closer reads");
      }
      if (fit && sigma > 1.0 && sigma < 15.0)
        sigma_steps_ = 0.7 * sigma_steps_ + 0.3 * sigma;  // learn the width for saturated tops
      path.push_back(fit ? "peak fit" : "no fit");
    } else {
      // Saturated top: walk out to the first unsaturated read on each side.
      std::optional<std::pair<int, int>> side[2];
      for (int k = 0; k < 2; ++k) {
        const int dir = k == 0 ? -1 : 1;
        for (int tries = 0; tries < 4; ++tries) {
          std::optional<std::pair<int, int>> flank;
          for (const auto& [s, l] : reader.cache())
            if ((s - b) * dir > 0 && l < fs &&
                (!flank || std::abs(s - b) < std::abs(flank->first - b)))
              flank = std::make_pair(s, l);
          // The nearest unsaturated read must lie beyond every saturated one on that side.
          bool beyond = flank.has_value();
          for (const auto& [s, l] : reader.cache())
            if (flank && l >= fs && (s - flank->first) * dir > 0) beyond = false;
          if (beyond) {
            side[k] = flank;
            break;
          }
          int far = b;
          for (const auto& [s, l] : reader.cache())
            if ((s - far) * dir > 0) far = s;
          if (!reader.read(far + dir * d)) return b;
        }
      }
      if (side[0] && side[1]) {
        const double q1 = level_to_q(side[0]->second, fs), q2 = level_to_q(side[1]->second, fs);
        const double s1 = side[0]->first, s2 = side[1]->first;
        fit = 0.5 * (s1 + s2) +
              sigma_steps_ * sigma_steps_ * (std::log(q1) - std::log(q2)) / (s1 - s2);
        fit = std::clamp(*fit, s1, s2);
      }
      path.push_back("saturated top, flank fit");
    }
    if (!fit) return b;
    const int f = reader.clamp(*fit);
    reader.set_repeats(1);  // the confirming read only guards against a wrong fit
    auto fl = reader.read(f);
    if (!fl) return b;
    std::tie(b, bl) = reader.best();
    // One count of slack: the level is an integer display, and a weak return's reads differ by
    // that much from one read to the next.
    return *fl >= o_.accept_ratio * bl - 1.0 ? f : b;
  }

  static std::string join(const std::vector<std::string>& parts) {
    std::string s;
    for (const auto& p : parts) s += (s.empty() ? "" : "; ") + p;
    return s;
  }
  FastFocusOptions o_;
  DeviceInfoCache info_;
  double sigma_steps_;
};

}  // namespace

double level_to_q(int level, int full_scale) {
  const double u = std::clamp(double(level) / full_scale, 1e-4, 1.0 - 1.0 / (2.0 * full_scale));
  return -std::log(1.0 - u);
}

std::optional<double> fit_peak(const std::vector<FocusSample>& samples, int full_scale,
                               double* sigma_steps) {
  double mx = 0;
  for (const auto& s : samples)
    if (s.level < full_scale) mx = std::max(mx, level_to_q(s.level, full_scale));
  std::vector<FocusSample> use;
  for (const auto& s : samples)
    if (s.level > 0 && s.level < full_scale && level_to_q(s.level, full_scale) >= 0.1 * mx)
      use.push_back(s);
  {
    std::vector<int> steps;
    for (const auto& s : use) steps.push_back(s.step);
    std::sort(steps.begin(), steps.end());
    if (std::unique(steps.begin(), steps.end()) - steps.begin() < 3) return std::nullopt;
  }
  double mean = 0;
  for (const auto& s : use) mean += s.step;
  mean /= double(use.size());
  Eigen::MatrixXd a(use.size(), 3);
  Eigen::VectorXd b(use.size());
  int lo = use.front().step, hi = use.front().step;
  for (std::size_t i = 0; i < use.size(); ++i) {
    const double x = use[i].step - mean;
    // Inverse standard deviation of ln q for a read error of about one count:
    // d ln q / d level = 1 / ((full_scale - level) q), so small and near-saturated levels weigh
    // less.
    const double q = level_to_q(use[i].level, full_scale);
    const double w = (full_scale - use[i].level) * q / full_scale;
    a.row(i) << w, w * x, w * x * x;
    b(i) = w * std::log(level_to_q(use[i].level, full_scale));
    lo = std::min(lo, use[i].step);
    hi = std::max(hi, use[i].step);
  }
  const Eigen::Vector3d c = a.colPivHouseholderQr().solve(b);
  if (!(c(2) < 0.0)) return std::nullopt;
  const double vertex = mean - c(1) / (2.0 * c(2));
  if (!(vertex >= lo && vertex <= hi)) return std::nullopt;
  if (sigma_steps) *sigma_steps = std::sqrt(-1.0 / (2.0 * c(2)));
  return vertex;
}

std::optional<double> fit_peak_step(const std::vector<FocusSample>& samples, int full_scale) {
  return fit_peak(samples, full_scale, nullptr);
}

void FocusResidualTable::add(double distance_m, double residual_steps) {
  if (!(distance_m > 0) || !std::isfinite(residual_steps)) return;
  const std::pair<double, double> p{1.0 / distance_m, residual_steps};
  points_.insert(std::upper_bound(points_.begin(), points_.end(), p), p);
}

std::optional<FocusResidualTable::Prediction> FocusResidualTable::at(double distance_m) const {
  if (points_.empty() || !(distance_m > 0)) return std::nullopt;
  const double x = 1.0 / distance_m;
  if (points_.size() == 1) return Prediction{points_[0].second, knot_error_ + 10.0};
  auto slope = [&](std::size_t i) {  // of the segment i, i+1
    const double dx = points_[i + 1].first - points_[i].first;
    return dx > 0 ? (points_[i + 1].second - points_[i].second) / dx : 0.0;
  };
  if (x <= points_.front().first || x >= points_.back().first) {
    const bool low = x <= points_.front().first;
    const auto& end = low ? points_.front() : points_.back();
    const double k = slope(low ? 0 : points_.size() - 2);
    return Prediction{end.second, knot_error_ + std::abs(k * (x - end.first))};
  }
  const auto hi = std::upper_bound(points_.begin(), points_.end(), std::pair{x, -1e300});
  const auto lo = hi - 1;
  const double u = (x - lo->first) / (hi->first - lo->first);
  const double r = lo->second + u * (hi->second - lo->second);
  // A smooth curve departs from its chord most in the middle of the segment; half the change
  // across the segment bounds that for the gently curved residual of a lens.
  const double e = knot_error_ + 0.5 * std::abs(hi->second - lo->second) * 4.0 * u * (1.0 - u);
  return Prediction{r, e};
}

void FocusMemory::add(double distance_m, double residual_steps) {
  if (!(distance_m > 0) || !std::isfinite(residual_steps)) return;
  entries_.emplace_back(1.0 / distance_m, residual_steps);
  if (entries_.size() > 256) entries_.erase(entries_.begin());
}

std::optional<double> FocusMemory::residual_at(double distance_m, double max_inverse_gap) const {
  if (!(distance_m > 0)) return std::nullopt;
  const double inv = 1.0 / distance_m;
  // Inverse-gap weighted mean of the entries close in 1/D (the newest count as much as the old).
  double wsum = 0, rsum = 0;
  for (const auto& [i, r] : entries_) {
    const double gap = std::abs(i - inv);
    if (gap > max_inverse_gap) continue;
    const double w = 1.0 / (gap + 1e-4);
    wsum += w;
    rsum += w * r;
  }
  if (wsum == 0) return std::nullopt;
  return rsum / wsum;
}

std::unique_ptr<Focuser> make_builtin_focuser(BuiltinFocusOptions options) {
  return std::make_unique<BuiltinFocuser>(options);
}
std::unique_ptr<Focuser> make_paper_focuser(PaperFocusOptions options) {
  return std::make_unique<PaperFocuser>(options);
}
std::unique_ptr<Focuser> make_fast_focuser(FastFocusOptions options) {
  return std::make_unique<FastFocuser>(options);
}
std::unique_ptr<Focuser> make_focuser(FocusStrategy strategy) {
  switch (strategy) {
    case FocusStrategy::builtin: return make_builtin_focuser();
    case FocusStrategy::paper: return make_paper_focuser();
    case FocusStrategy::fast: return make_fast_focuser();
  }
  return make_fast_focuser();
}

const char* to_string(FocusStrategy strategy) {
  switch (strategy) {
    case FocusStrategy::builtin: return "builtin";
    case FocusStrategy::paper: return "paper";
    case FocusStrategy::fast: return "fast";
  }
  return "?";
}

std::optional<FocusStrategy> focus_strategy_from_string(const std::string& name) {
  if (name == "builtin") return FocusStrategy::builtin;
  if (name == "paper") return FocusStrategy::paper;
  if (name == "fast") return FocusStrategy::fast;
  return std::nullopt;
}

}  // namespace ldv::control
