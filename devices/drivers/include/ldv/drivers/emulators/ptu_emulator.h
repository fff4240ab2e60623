#pragma once
// A PTU-D46/E46 speaking the ASCII protocol on top of any PanTiltUnit. It starts like a unit
// after power-up: echo on, verbose feedback; a TCP client first receives a banner.
#include <memory>
#include <string>

#include "ldv/devices/pan_tilt_unit.h"
#include "ldv/drivers/emulators/emulator.h"

namespace ldv::drivers {

struct PtuEmulatorOptions {
  FaultOptions faults;
  int link_baud = 9600;  // 0: charge no transmission time (TCP)
  // Resolution reported by PR/TR when the backing unit reports none (the D46's fine step mode).
  double default_resolution_arcsec = 46.2857;
  std::string version = "Pan-Tilt Controller v3.2.1, (C)2026 emulated PTU-D46";
};

class PtuEmulator final : public Emulator {
 public:
  static Result<std::unique_ptr<PtuEmulator>> create(std::shared_ptr<PanTiltUnit> backing,
                                                     std::unique_ptr<Transport> transport,
                                                     std::shared_ptr<Clock> clock,
                                                     PtuEmulatorOptions options = {});
  ~PtuEmulator() override;
  // Sends an asynchronous limit notice ("!P" or "!T") in front of the next reply.
  void inject_limit_notice(bool pan);
  double resolution_arcsec() const { return res_arcsec_; }

 protected:
  std::optional<Bytes> next_request(Bytes& buffer) override;
  std::vector<Bytes> handle(const Bytes& request) override;
  void on_connect() override;
  Bytes unsolicited() override;

 private:
  PtuEmulator(std::shared_ptr<PanTiltUnit> backing, std::unique_ptr<Transport> transport,
              std::shared_ptr<Clock> clock, PtuEmulatorOptions options, PtuLimits limits);
  std::string reply_for(const std::string& token);
  std::string value(const std::string& verbose_prefix, const std::string& v) const;
  std::string move_axis(bool pan, long counts);

  std::shared_ptr<PanTiltUnit> backing_;
  PtuEmulatorOptions options_;
  double res_arcsec_ = 0.0;
  long pan_min_ = 0, pan_max_ = 0, tilt_min_ = 0, tilt_max_ = 0;
  long upper_speed_ = 0;
  long pan_target_ = 0, tilt_target_ = 0;
  long pan_speed_ = 0, tilt_speed_ = 0;
  bool echo_ = true, terse_ = false;
  std::string pending_notice_;
};

}  // namespace ldv::drivers
