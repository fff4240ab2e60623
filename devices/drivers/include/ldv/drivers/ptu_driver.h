#pragma once
// PanTiltUnit driver for the FLIR / Directed Perception PTU-D46/E46 ASCII protocol over any
// transport (serial, or the E-series' TCP port 4000). At start it turns echo off, selects terse
// feedback and independent position mode, and reads the resolution, position limits and upper
// speeds from the unit; moves outside those limits are refused before anything is sent.
#include <memory>
#include <mutex>
#include <string>

#include "ldv/devices/clock.h"
#include "ldv/devices/pan_tilt_unit.h"
#include "ldv/drivers/link.h"
#include "ldv/drivers/ptu_codec.h"
#include "ldv/drivers/transport.h"

namespace ldv::drivers {

struct PtuDriverOptions {
  std::string name = "PTU";
  LinkOptions link;
  double await_margin_s = 2.0;  // real seconds added to await_motion's timeout for the 'A' reply
};

struct PtuInfo {
  std::string version;  // the unit's 'V' answer
  double pan_resolution_arcsec = 0.0, tilt_resolution_arcsec = 0.0;
  long pan_min = 0, pan_max = 0, tilt_min = 0, tilt_max = 0;  // counts
  long pan_upper_speed = 0, tilt_upper_speed = 0;             // counts/s (0: not reported)
};

class PtuDriver final : public PanTiltUnit {
 public:
  // Configures the unit and reads its parameters; fails with the first reply that did not fit.
  static Result<std::unique_ptr<PtuDriver>> connect(std::unique_ptr<Transport> transport,
                                                    std::shared_ptr<Clock> clock,
                                                    PtuDriverOptions options = {});
  ~PtuDriver() override;

  std::string name() const override { return options_.name; }
  Result<PtuLimits> limits() override;
  Status move_to(double pan_rad, double tilt_rad) override;
  Status move_by(double delta_pan_rad, double delta_tilt_rad) override;
  Status set_speed(double pan_rad_s, double tilt_rad_s) override;
  Status await_motion(double timeout_s = 10.0) override;
  Status halt() override;
  Result<geom::PanTilt> position() override;

  PtuInfo info() const;
  LinkStats stats() const;
  std::string transport_description() const;

 private:
  PtuDriver(std::unique_ptr<Transport> transport, std::shared_ptr<Clock> clock,
            PtuDriverOptions options);
  enum class Expect { ok, count, real, text };
  struct Answer {
    std::string text;
    long count = 0;
    double real = 0.0;
  };
  Status configure();
  // One request, with retries, resynchronisation and reconnection. Caller holds mutex_.
  Result<Answer> transact(const std::string& command, Expect expect, double timeout_s = -1.0);
  Result<Answer> attempt(const std::string& command, Expect expect, double timeout_s);
  void absorb_pending();
  Status check_target(long pan_counts, long tilt_counts, double pan_rad, double tilt_rad) const;

  std::unique_ptr<Transport> transport_;
  std::shared_ptr<Clock> clock_;
  PtuDriverOptions options_;
  FrameReader reader_{'\n'};
  mutable std::mutex mutex_;
  LinkStats stats_;
  PtuInfo info_;
  long commanded_pan_ = 0, commanded_tilt_ = 0;
  bool configuring_ = false;
};

}  // namespace ldv::drivers
