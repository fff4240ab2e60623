#pragma once
// A Sony VISCA camera (serial or VISCA over IP) on top of any PtzCamera. Pan/tilt counts and the
// zoom range come from the same ViscaModel the driver is configured with; the pictures are passed
// through grab() (VISCA carries no video).
#include <memory>

#include "ldv/devices/ptz_camera.h"
#include "ldv/drivers/emulators/emulator.h"
#include "ldv/drivers/visca_camera.h"

namespace ldv::drivers {

struct ViscaEmulatorOptions {
  FaultOptions faults;
  bool over_ip = false;
  int link_baud = 9600;  // 0 for UDP
  ViscaModel model;
};

class ViscaEmulator final : public Emulator {
 public:
  static Result<std::unique_ptr<ViscaEmulator>> create(std::shared_ptr<PtzCamera> backing,
                                                       std::unique_ptr<Transport> transport,
                                                       std::shared_ptr<Clock> clock,
                                                       ViscaEmulatorOptions options = {});
  ~ViscaEmulator() override;
  // The backing camera's frame, serialised with the protocol traffic.
  Result<CameraFrame> grab(double timeout_s);
  Result<PtzLimits> backing_limits();
  // A model whose counts cover the backing camera's limits at the given count size.
  static ViscaModel model_for(const PtzLimits& limits, double deg_per_count = 0.075);

 protected:
  std::optional<Bytes> next_request(Bytes& buffer) override;
  std::vector<Bytes> handle(const Bytes& request) override;
  std::vector<Bytes> damage(std::vector<Bytes> replies, FaultKind kind) override;
  void on_silence_end() override;
  Bytes unsolicited() override;  // the completion of a zoom that has arrived

 private:
  ViscaEmulator(std::shared_ptr<PtzCamera> backing, std::unique_ptr<Transport> transport,
                std::shared_ptr<Clock> clock, ViscaEmulatorOptions options);
  std::vector<Bytes> handle_visca(const Bytes& packet);

  std::shared_ptr<PtzCamera> backing_;
  ViscaEmulatorOptions options_;
  int address_ = 1;
  bool need_sequence_reset_ = false;
  // The zoom in travel: the socket its ACK named (0: none) and, over IP, its command's number.
  int zoom_socket_ = 0;
  std::uint32_t zoom_sequence_ = 0, request_sequence_ = 0;
};

}  // namespace ldv::drivers
