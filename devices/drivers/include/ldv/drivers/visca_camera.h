#pragma once
// PtzCamera driver: Sony VISCA for pan/tilt/zoom over serial (packets end with FF) or over IP
// (UDP 52381, 8-byte header, sequence numbers reset at start and whenever the camera asks), and
// a FrameSource for the pictures.
//
// VISCA has no inquiry for the pan/tilt range or the angle of one count: those come from the
// camera model in the device configuration (ViscaModel; EVI-D70 figures by default).
#include <memory>
#include <mutex>
#include <string>

#include "ldv/devices/clock.h"
#include "ldv/devices/ptz_camera.h"
#include "ldv/drivers/frame_source.h"
#include "ldv/drivers/link.h"
#include "ldv/drivers/transport.h"
#include "ldv/drivers/visca_codec.h"

namespace ldv::drivers {

struct ViscaModel {
  double pan_deg_per_count = 0.075, tilt_deg_per_count = 0.075;
  int pan_min_counts = -2267, pan_max_counts = 2267;   // EVI-D70: +-170 deg
  int tilt_min_counts = -400, tilt_max_counts = 1200;  // -30 .. +90 deg
  int zoom_min = 0, zoom_max = 0x4000;
  int pan_speed = 0x18, tilt_speed = 0x14;  // used for absolute moves
};

struct ViscaOptions {
  std::string name = "PTZ";
  bool over_ip = false;  // true: the transport is UDP and packets carry the VISCA-IP header
  int address = 1;
  ViscaModel model;
  LinkOptions link;
  double completion_timeout_s = 10.0;  // real time for a move's completion message
  // How often await_zoom() asks the zoom position while it waits for the completion (clock
  // time: real on a real camera, device time on the emulator's fast clock).
  double zoom_poll_s = 0.03;
};

struct ViscaInfo {
  int vendor = 0, model = 0, rom = 0, sockets = 0;  // version inquiry
};

class ViscaCamera final : public PtzCamera {
 public:
  static Result<std::unique_ptr<ViscaCamera>> connect(std::unique_ptr<Transport> transport,
                                                      std::unique_ptr<FrameSource> video,
                                                      std::shared_ptr<Clock> clock,
                                                      ViscaOptions options = {});
  ~ViscaCamera() override;

  std::string name() const override { return options_.name; }
  Result<CameraFrame> grab(double timeout_s = 1.0) override;
  Status move_to(double pan_rad, double tilt_rad) override;
  // Zoom direct: set_zoom() waits for the camera's completion message; start_zoom() returns at
  // its ACK, and await_zoom() waits for the completion (or reads the zoom at its target, should
  // the completion be lost), asking the zoom position every zoom_poll_s meanwhile.
  Status set_zoom(int zoom_position) override;
  Status start_zoom(int zoom_position) override;
  Status await_zoom(double timeout_s = 10.0) override;
  Result<PtzPosition> position() override;
  Result<PtzLimits> limits() override;

  ViscaInfo info() const;
  LinkStats stats() const;
  std::string transport_description() const;

 private:
  ViscaCamera(std::unique_ptr<Transport> transport, std::unique_ptr<FrameSource> video,
              std::shared_ptr<Clock> clock, ViscaOptions options);
  Status configure();
  // Sends one packet and collects the replies: commands wait for ACK then completion, inquiries
  // for the completion only. Returns the completion payload. Caller holds mutex_.
  // `ack_only`: a command returns at its ACK, its completion left to await_zoom().
  Result<Bytes> transact(const Bytes& packet, bool inquiry, double timeout_s,
                         bool ack_only = false);
  Result<Bytes> attempt(const Bytes& packet, bool inquiry, double timeout_s, bool ack_only);
  Result<Bytes> receive(double timeout_s);  // one VISCA packet (IP header removed)
  Status send(const Bytes& packet, bool inquiry);
  Status reset_sequence();
  void resync();
  // Reads what has already arrived, taking the zoom's completion from it (serial: bytes
  // buffered; IP: datagrams queued). Anything else is stale.
  void drain_unsolicited();
  // Whether `packet` is the completion or error of the zoom started by start_zoom(), taken.
  bool take_zoom_reply(const Bytes& packet);
  Result<int> zoom_position_locked();
  Status await_zoom_locked(double timeout_s);

  std::unique_ptr<Transport> transport_;
  std::unique_ptr<FrameSource> video_;
  std::shared_ptr<Clock> clock_;
  ViscaOptions options_;
  FrameReader reader_{visca::kTerminator, 64};
  mutable std::mutex mutex_;
  LinkStats stats_;
  ViscaInfo info_;
  std::uint32_t sequence_ = 0;
  bool sequence_error_ = false;
  // The zoom in travel: the socket its ACK named (0: none), its IP sequence number and target.
  // `zoom_pending_` clears at its completion; its status is what await_zoom() returns.
  int zoom_socket_ = 0;
  std::uint32_t zoom_sequence_ = 0;
  int zoom_target_ = 0;
  bool zoom_pending_ = false;
  Status zoom_status_;
};

}  // namespace ldv::drivers
