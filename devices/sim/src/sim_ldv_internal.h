#pragma once
// The simulated vibrometer's class, shared by sim_ldv.cpp and sim_velocity.cpp (the velocity
// output reads the decoder range and the model without sending serial commands, as the real
// analog output does).
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "ldv/sim/sim_ldv.h"

namespace ldv::sim {

// Surface key of a hit for the seeded parts of the model.
int surface_key(const BeamHit& hit);
// True level (no read noise) of whatever the beam hits, 0 when it hits nothing.
double true_level_for_hit(const BeamHit& hit, double focus_step, std::uint64_t seed,
                          const LevelModelParams& params);

class SimVibrometer final : public Vibrometer {
 public:
  SimVibrometer(std::shared_ptr<World> world, std::shared_ptr<Clock> clock, std::uint64_t seed,
                LevelModelParams params);

  std::string name() const override { return "Polytec OFV-5000 / OFV-505 (simulated)"; }
  Result<FocusRange> focus_range() override;
  Result<int> focus_step() override;
  Status set_focus_step(int step) override;
  Status start_autofocus(AutofocusSpan span) override;
  Status start_autofocus_area(int min_step, int max_step) override;
  Result<AutofocusStatus> autofocus_status() override;
  Result<int> signal_level() override;
  Result<int> signal_level_full_scale() override;
  Status set_laser(bool on) override;
  Result<bool> laser_on() override;
  Status set_velocity_range(double mm_s_per_v) override;
  Result<double> velocity_range() override;
  std::uint64_t commands_sent() const override;

  // Without a serial command (analog output, truth).
  double range_mm_s_per_v() const;
  bool laser_state() const;
  double focus_position_at(double time_s) const;  // the motor, during searches too
  const LevelModelParams& params() const { return params_; }
  std::uint64_t seed() const { return seed_; }
  const std::shared_ptr<World>& world() const { return world_; }
  const std::shared_ptr<Clock>& clock() const { return clock_; }

 private:
  // One built-in autofocus search, precomputed when it starts: the motor approaches the nearer
  // end of the span, sweeps to the other end sampling the level, returns to the best sample.
  struct Search {
    double t_start = 0, t_sweep_begin = 0, t_sweep_end = 0, t_return_end = 0, t_found = 0;
    double from_step = 0, sweep_begin_step = 0, sweep_end_step = 0;
    int result_step = 0;
    bool failed = false;
  };

  void round_trip();                 // one command and its reply; caller holds line_mutex_ only
  void update_locked(double now_s);  // finishes a search whose time has come
  double position_locked(double t) const;
  Status start_search_locked(int min_step, int max_step);
  int read_level_locked(double time_s, double focus_step, std::uint64_t noise_key) const;

  std::shared_ptr<World> world_;
  std::shared_ptr<Clock> clock_;
  std::uint64_t seed_;
  LevelModelParams params_;

  std::mutex line_mutex_;           // the serial line: one command at a time (held while waiting)
  mutable std::mutex state_mutex_;  // the state below (held briefly)
  double focus_step_ = 0;           // motor position when idle
  double motion_from_step_ = 0, motion_start_s_ = 0, motion_end_s_ = 0;  // last focus move
  bool laser_on_ = true;
  double range_mm_s_per_v_ = 1.0;
  std::uint64_t commands_ = 0;
  std::uint64_t readings_ = 0;
  std::uint64_t searches_ = 0;
  std::optional<Search> search_;
  AutofocusState last_state_ = AutofocusState::idle;
};

}  // namespace ldv::sim
