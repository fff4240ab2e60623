#pragma once
// A Polytec OFV-5000 controller's RS-232 command set on top of any Vibrometer. Starts with echo
// on and acknowledgements off, as a controller after power-up.
#include <memory>

#include "ldv/devices/vibrometer.h"
#include "ldv/drivers/emulators/emulator.h"

namespace ldv::drivers {

struct PolytecEmulatorOptions {
  FaultOptions faults;
  int link_baud = 115200;
  std::string controller_name = "OFV-5000 (emulated)";
  std::vector<double> velocity_ranges_mm_s_per_v{1, 2, 10, 50};
};

class PolytecEmulator final : public Emulator {
 public:
  static Result<std::unique_ptr<PolytecEmulator>> create(std::shared_ptr<Vibrometer> backing,
                                                         std::unique_ptr<Transport> transport,
                                                         std::shared_ptr<Clock> clock,
                                                         PolytecEmulatorOptions options = {});
  ~PolytecEmulator() override;

 protected:
  std::optional<Bytes> next_request(Bytes& buffer) override;
  std::vector<Bytes> handle(const Bytes& request) override;

 private:
  PolytecEmulator(std::shared_ptr<Vibrometer> backing, std::unique_ptr<Transport> transport,
                  std::shared_ptr<Clock> clock, PolytecEmulatorOptions options);
  // The reply line without LF; empty for a Set when acknowledgements are off.
  std::string reply_for(const std::string& line, bool& is_set);

  std::shared_ptr<Vibrometer> backing_;
  PolytecEmulatorOptions options_;
  bool echo_ = true, acknowledge_ = false;
  AutofocusSpan span_ = AutofocusSpan::full;
  bool area_mode_ = false;
  int area_min_ = 0, area_max_ = 0;
};

}  // namespace ldv::drivers
