#pragma once
// Vibrometer driver for the Polytec OFV-5000 controller (+ OFV-505 head) over RS-232. At start it
// turns the echo off and acknowledgements on (so every request has exactly one reply line), and
// reads the focus range, the signal level's full scale and the velocity ranges with GetDevInfo.
// The velocity signal itself is not here: it leaves the controller as an analog voltage
// (VelocitySource, digitised by the audio layer).
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "ldv/devices/clock.h"
#include "ldv/devices/vibrometer.h"
#include "ldv/drivers/link.h"
#include "ldv/drivers/polytec_codec.h"
#include "ldv/drivers/transport.h"

namespace ldv::drivers {

struct PolytecOptions {
  std::string name = "LDV";
  LinkOptions link;
  int velocity_decoder = 0;  // VeloDec index
};

struct PolytecInfo {
  std::string controller_name;
  FocusRange focus;
  int level_full_scale = 0;
  std::vector<double> velocity_ranges_mm_s_per_v;
};

class PolytecVibrometer final : public Vibrometer {
 public:
  static Result<std::unique_ptr<PolytecVibrometer>> connect(std::unique_ptr<Transport> transport,
                                                            std::shared_ptr<Clock> clock,
                                                            PolytecOptions options = {});
  ~PolytecVibrometer() override;

  std::string name() const override { return options_.name; }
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
  std::uint64_t commands_sent() const override { return commands_sent_.load(); }

  PolytecInfo info() const;
  LinkStats stats() const;
  std::string transport_description() const;

 private:
  PolytecVibrometer(std::unique_ptr<Transport> transport, std::shared_ptr<Clock> clock,
                    PolytecOptions options);
  Status configure();
  // One request and its one reply line (value or ack). Caller holds mutex_.
  Result<std::string> transact(const polytec::Request& request);
  Result<std::string> attempt(const std::string& line, bool is_set);
  Result<int> get_int(const std::string& device, const std::string& property);

  std::unique_ptr<Transport> transport_;
  std::shared_ptr<Clock> clock_;
  PolytecOptions options_;
  FrameReader reader_{'\n'};
  mutable std::mutex mutex_;
  LinkStats stats_;
  PolytecInfo info_;
  std::atomic<std::uint64_t> commands_sent_{0};
};

}  // namespace ldv::drivers
