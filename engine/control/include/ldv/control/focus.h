#pragma once
// Focusing the LDV (Section IV.B, Table 2): three strategies behind one interface.
//   builtin  the device's own full-range autofocus (about 15 s; known to lock onto secondary
//   peaks); paper    the paper's multi-scale search: predicted step from the triangulated distance
//   (eq. 13),
//            a coarse scan of n points over [S - s, S + s] (eq. 14), then every step of a fine
//            window around the best coarse point;
//   fast     ours: predicted step, a coarse scan over the honest uncertainty of the prediction (the
//            eq. 14 offset and the calibrated law's model error), a Gaussian peak fit in log level,
//            one confirming read, and fall-backs that extend the search when the peak sits at the
//            edge or the curve is flat. It judges "flat" by contrast, not by absolute level, so the
//            HeNe dips (which scale the whole curve down) do not send it into a long sweep.
// All strategies are synchronous, spend device time only through the Vibrometer (and so the shared
// Clock), and stop early when the stop token is set.
#include <cstdint>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include "ldv/control/commands.h"
#include "ldv/control/snapshot.h"
#include "ldv/devices/clock.h"
#include "ldv/devices/vibrometer.h"
#include "ldv/geometry/focus_law.h"

namespace ldv::control {

class FocusMemory;
class FocusResidualTable;

struct FocusRequest {
  std::optional<double> distance_m;  // triangulated focus distance D; empty when unknown
  double distance_error_m = 0.0;     // eq. 9 error bar on D
  geom::FocusLaw law;                // calibrated eq. 13
  double model_error_steps = 25.0;   // how far the true best step may sit from eq. 13 (NOTES 4)
  // Learned corrections to eq. 13 (best step minus prediction) at earlier distances; when one is
  // near this distance (in 1/D) the prediction uses it and the window shrinks.
  const FocusMemory* memory = nullptr;
  // Residuals of eq. 13 measured by the calibration's focus-curve step (NOTES 4: "or a residual
  // table from calibration"); when given, the fast strategy centres its search on eq. 13 plus the
  // interpolated residual and sizes it from the table's own uncertainty instead of
  // model_error_steps. The paper's strategy ignores it (eq. 13 and eq. 14 only, as published).
  const FocusResidualTable* residuals = nullptr;
  // The device's focus range and level full scale if already known (read at connect); otherwise
  // the strategy asks the device (two more commands).
  std::optional<FocusRange> range;
  std::optional<int> full_scale;
  // Ours only: when nothing shows within three windows of the prediction, sweep the whole range
  // (about 15 s). The mission says no: a surface with no return near its triangulated distance
  // is not worth it when other candidates wait.
  bool allow_full_range_sweep = true;
  // Ours only: the mean level of the best surface the caller has already measured (0: none).
  // Hypothesis-and-test only needs to know whether this surface can beat it, so once the reads
  // bracket a peak below worth_ratio of it, or show no return near the prediction, the search
  // stops there (FocusOutcome::below_worth) instead of refining or sweeping wider.
  double worth_level = 0.0;
};

// Residuals of eq. 13 learned from earlier focus results, interpolated in 1/D. The engine keeps
// one per session; the real lens departs from eq. 13 smoothly, so a residual measured at 30 m
// is a good prediction at 31 m.
class FocusMemory {
 public:
  void add(double distance_m, double residual_steps);
  // Residual near this distance (nearest neighbours within max_inverse_gap in 1/D), or empty.
  std::optional<double> residual_at(double distance_m, double max_inverse_gap = 0.004) const;
  std::size_t size() const { return entries_.size(); }

 private:
  std::vector<std::pair<double, double>> entries_;  // (1/D, residual)
};

// Eq. 13's residual (true best step minus prediction) measured at calibration distances,
// interpolated linearly in 1/D. The residual of a real lens is smooth in 1/D, so the error of the
// interpolation is bounded by how much the residual changes across the segment; beyond the end
// points the end value is held and the error grows with the end segment's slope.
class FocusResidualTable {
 public:
  struct Prediction {
    double residual_steps = 0;
    double error_steps = 0;  // one-sided bound used to size the search window
  };
  // `knot_error_steps`: how well one calibration point is known (the device's autofocus lands
  // within about 1-2 steps of the best, and speckle moves the peak by a fraction of a step).
  explicit FocusResidualTable(double knot_error_steps = 2.0) : knot_error_(knot_error_steps) {}
  void add(double distance_m, double residual_steps);
  std::optional<Prediction> at(double distance_m) const;
  std::size_t size() const { return points_.size(); }

 private:
  double knot_error_;
  std::vector<std::pair<double, double>> points_;  // (1/D, residual), sorted by 1/D
};

struct FocusOutcome {
  Status status;                     // ok, cancelled, or the device error that stopped it
  int step = 0;                      // where the focus was left
  int level = 0;                     // level read there
  int predicted_step = -1;           // eq. 13 prediction (-1 without a distance)
  double device_time_s = 0.0;        // device time spent (shared clock)
  std::uint64_t commands = 0;        // LDV controller commands sent
  int level_reads = 0;               // signal-level reads
  std::vector<FocusSample> samples;  // every (step, level) read, in order
  std::string path;                  // what the strategy did, for the log ("fit", "widened", ...)
  bool below_worth = false;          // stopped early: cannot beat the request's worth_level
};

class Focuser {
 public:
  virtual ~Focuser() = default;
  virtual std::string name() const = 0;
  virtual FocusOutcome focus(Vibrometer& ldv, Clock& clock, const FocusRequest& request,
                             std::stop_token stop = {}) = 0;
};

struct BuiltinFocusOptions {
  AutofocusSpan span = AutofocusSpan::full;
  double poll_period_s = 0.25;
  double timeout_s = 40.0;
};

struct PaperFocusOptions {
  int coarse_points = 5;        // n
  double min_half_range = 9.0;  // the paper's ranges were 18-20 steps (Table 2)
  // Fine scan: every step of a 13-step window (the paper's "10-20 steps"; with the simulator's
  // device timing this window gives the paper's measured 1.0 s in total).
  int fine_half_window = 6;
};

struct FastFocusOptions {
  int probe_spacing = 6;       // first reads at S-6, S, S+6 (the peak's sigma is about 4 steps)
  double window_sigmas = 1.0;  // search window = this x hypot(eq. 14 offset, model error)
  int min_half_window = 8;     // never search less than this either side of the prediction
  double flat_contrast = 1.3;  // max/min below this: no peak in sight
  int noise_floor_level = 2;   // a maximum at or below this is "no return"
  double accept_ratio = 0.97;  // keep the fitted step if its read is within this of the best
  // (less one count). A weak return (first read below this) is read twice at each step.
  int repeat_below_level = 30;
  int secondary_separation_steps = 25;  // secondary focus peaks sit at least this far off
  double peak_sigma_steps = 4.0;        // prior width of the peak in q, refined by each 3-point fit
  double device_sweep_s_per_step = 13.8 / 3300.0;  // the device's own sweep rate (poll timing)
  // A bracketed peak whose best read is below this fraction of FocusRequest::worth_level is not
  // worth refining. Speckle makes two surfaces' levels scatter by about 30 % (log-normal sigma
  // 0.2 each, NOTES 5), so 0.6 leaves a surface that truly beats the best less than a 5 % chance
  // of being dropped.
  double worth_ratio = 0.6;
};

std::unique_ptr<Focuser> make_builtin_focuser(BuiltinFocusOptions options = {});
std::unique_ptr<Focuser> make_paper_focuser(PaperFocusOptions options = {});
std::unique_ptr<Focuser> make_fast_focuser(FastFocusOptions options = {});
std::unique_ptr<Focuser> make_focuser(FocusStrategy strategy);
const char* to_string(FocusStrategy strategy);
std::optional<FocusStrategy> focus_strategy_from_string(const std::string& name);

// The level indicator compresses the collected light q as level = full_scale (1 - exp(-q))
// (NOTES 5, from the paper's Table 2); the focus peak is Gaussian in q, so fits work on
// ln q = ln(-ln(1 - level / full_scale)). Saturated readings carry no information and are left out.
double level_to_q(int level, int full_scale);

// Gaussian peak (parabola in ln q) through samples; empty when the samples do not bracket a
// maximum. Saturated samples are left out so a clipped plateau is fitted from its flanks.
std::optional<double> fit_peak_step(const std::vector<FocusSample>& samples, int full_scale);

}  // namespace ldv::control
