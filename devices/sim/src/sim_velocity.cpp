// The simulated velocity output (first version: timing only, silence). The physics follows.
#include <algorithm>
#include <cmath>

#include "ldv/sim/speech.h"
#include "sim_ldv_internal.h"

namespace ldv::sim {

namespace {

class SimVelocitySource final : public VelocitySource {
 public:
  SimVelocitySource(std::shared_ptr<World> world, std::shared_ptr<Clock> clock,
                    std::shared_ptr<Vibrometer> ldv, std::uint64_t seed, double rate_hz)
      : world_(std::move(world)),
        clock_(std::move(clock)),
        ldv_(std::move(ldv)),
        seed_(seed),
        rate_hz_(rate_hz) {}
  double sample_rate_hz() const override { return rate_hz_; }
  Result<VelocityBlock> read(std::size_t frames, double timeout_s) override {
    (void)timeout_s;
    if (!started_) {
      next_index_ = static_cast<std::uint64_t>(std::ceil(clock_->now_s() * rate_hz_));
      started_ = true;
    }
    VelocityBlock b;
    b.sample_rate_hz = rate_hz_;
    b.start_time_s = next_index_ / rate_hz_;
    b.volts.assign(frames, 0.0f);
    next_index_ += frames;
    clock_->sleep_until(next_index_ / rate_hz_);
    return b;
  }

 private:
  std::shared_ptr<World> world_;
  std::shared_ptr<Clock> clock_;
  std::shared_ptr<Vibrometer> ldv_;
  std::uint64_t seed_;
  double rate_hz_;
  bool started_ = false;
  std::uint64_t next_index_ = 0;
};

}  // namespace

std::shared_ptr<VelocitySource> make_sim_velocity_source(std::shared_ptr<World> world,
                                                         std::shared_ptr<Clock> clock,
                                                         std::shared_ptr<Vibrometer> ldv,
                                                         std::uint64_t seed,
                                                         double sample_rate_hz) {
  return std::make_shared<SimVelocitySource>(std::move(world), std::move(clock), std::move(ldv),
                                             seed, sample_rate_hz);
}

std::vector<float> clean_speech_pa_at_1m(const World&, int, double, std::size_t, double) {
  return {};
}

std::vector<float> clean_speech_pa_at(const World&, int, const Eigen::Vector3d&, double,
                                      std::size_t, double) {
  return {};
}

}  // namespace ldv::sim
