#include "ldv/drivers/emulators/visca_emulator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "ldv/drivers/visca_codec.h"

namespace ldv::drivers {

namespace {
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr int kSocket = 1;
}  // namespace

Result<std::unique_ptr<ViscaEmulator>> ViscaEmulator::create(std::shared_ptr<PtzCamera> backing,
                                                             std::unique_ptr<Transport> transport,
                                                             std::shared_ptr<Clock> clock,
                                                             ViscaEmulatorOptions options) {
  if (!backing || !transport)
    return Status(StatusCode::invalid_argument, "VISCA emulator: no backing camera or transport");
  std::unique_ptr<ViscaEmulator> e(new ViscaEmulator(std::move(backing), std::move(transport),
                                                     std::move(clock), std::move(options)));
  e->start();
  return e;
}

ViscaEmulator::ViscaEmulator(std::shared_ptr<PtzCamera> backing,
                             std::unique_ptr<Transport> transport, std::shared_ptr<Clock> clock,
                             ViscaEmulatorOptions options)
    : Emulator(options.over_ip ? "VISCA-IP emulator" : "VISCA emulator", std::move(transport),
               std::move(clock), options.faults, options.link_baud),
      backing_(std::move(backing)),
      options_(std::move(options)) {}

ViscaEmulator::~ViscaEmulator() {
  stop();
}

ViscaModel ViscaEmulator::model_for(const PtzLimits& l, double deg_per_count) {
  ViscaModel m;
  m.pan_deg_per_count = m.tilt_deg_per_count = deg_per_count;
  // Stay inside the camera's range (and inside 16 signed bits).
  auto counts = [&](double rad, bool up) {
    const double c = rad * kDegPerRad / deg_per_count;
    return static_cast<int>(
        std::clamp(up ? std::floor(c + 1e-9) : std::ceil(c - 1e-9), -32768.0, 32767.0));
  };
  m.pan_min_counts = counts(l.pan_min_rad, false);
  m.pan_max_counts = counts(l.pan_max_rad, true);
  m.tilt_min_counts = counts(l.tilt_min_rad, false);
  m.tilt_max_counts = counts(l.tilt_max_rad, true);
  m.zoom_min = l.zoom_min;
  m.zoom_max = std::min(l.zoom_max, 0xFFFF);
  return m;
}

Result<CameraFrame> ViscaEmulator::grab(double timeout_s) {
  std::lock_guard lock(state_mutex_);
  return backing_->grab(timeout_s);
}

Result<PtzLimits> ViscaEmulator::backing_limits() {
  std::lock_guard lock(state_mutex_);
  return backing_->limits();
}

void ViscaEmulator::on_silence_end() {
  // A camera that went away comes back with its sequence counter reset.
  if (options_.over_ip) need_sequence_reset_ = true;
}

std::optional<Bytes> ViscaEmulator::next_request(Bytes& buffer) {
  if (transport().is_datagram()) {
    if (buffer.empty()) return std::nullopt;
    Bytes d;
    d.swap(buffer);
    return d;
  }
  auto it = std::find(buffer.begin(), buffer.end(), visca::kTerminator);
  if (it == buffer.end()) return std::nullopt;
  Bytes p(buffer.begin(), it + 1);
  buffer.erase(buffer.begin(), it + 1);
  return p;
}

std::vector<Bytes> ViscaEmulator::handle_visca(const Bytes& packet) {
  const auto cmd = visca::decode_command(packet);
  const auto& m = options_.model;
  const int a = address_;
  if (cmd.kind == visca::CommandKind::address_set) {
    address_ = 1;
    return {visca::encode_address_reply(2)};
  }
  if (cmd.kind == visca::CommandKind::malformed) return {visca::encode_error(a, 0, visca::kSyntax)};
  if (cmd.address != address_) return {};  // for another camera on the chain
  switch (cmd.kind) {
    case visca::CommandKind::if_clear: return {visca::encode_completion(a, 0)};
    case visca::CommandKind::pan_tilt_absolute: {
      // Pan/tilt completes at once here; it takes the socket the zoom in travel does not hold.
      const int socket = zoom_socket_ == kSocket ? kSocket + 1 : kSocket;
      if (cmd.pan_speed < 1 || cmd.pan_speed > 0x18 || cmd.tilt_speed < 1 || cmd.tilt_speed > 0x17)
        return {visca::encode_error(a, 0, visca::kSyntax)};
      if (cmd.pan_counts < m.pan_min_counts || cmd.pan_counts > m.pan_max_counts ||
          cmd.tilt_counts < m.tilt_min_counts || cmd.tilt_counts > m.tilt_max_counts)
        return {visca::encode_error(a, kSocket, visca::kNotExecutable)};
      Status s = backing_->move_to(cmd.pan_counts * m.pan_deg_per_count / kDegPerRad,
                                   cmd.tilt_counts * m.tilt_deg_per_count / kDegPerRad);
      if (!s.ok())
        return {visca::encode_ack(a, socket),
                visca::encode_error(a, socket, visca::kNotExecutable)};
      return {visca::encode_ack(a, socket), visca::encode_completion(a, socket)};
    }
    case visca::CommandKind::zoom_direct: {
      if (cmd.zoom < m.zoom_min || cmd.zoom > m.zoom_max)
        return {visca::encode_error(a, kSocket, visca::kNotExecutable)};
      // The lens travels in the backing camera's time; the completion follows when it arrives
      // (unsolicited(), sent with the reply to a later request). A new target while it travels
      // re-targets it on the same socket, with one completion at the end.
      Status s = backing_->start_zoom(cmd.zoom);
      const int socket = zoom_socket_ != 0 ? zoom_socket_ : kSocket;
      if (!s.ok()) {
        zoom_socket_ = 0;
        return {visca::encode_ack(a, socket),
                visca::encode_error(a, socket, visca::kNotExecutable)};
      }
      if (backing_->await_zoom(0.0).ok()) {
        zoom_socket_ = 0;
        return {visca::encode_ack(a, socket), visca::encode_completion(a, socket)};
      }
      zoom_socket_ = socket;
      zoom_sequence_ = request_sequence_;
      return {visca::encode_ack(a, socket)};
    }
    case visca::CommandKind::pan_tilt_inquiry: {
      auto p = backing_->position();
      if (!p) return {visca::encode_error(a, 0, visca::kNotExecutable)};
      const int pc = static_cast<int>(std::lround(p->pan_rad * kDegPerRad / m.pan_deg_per_count));
      const int tc = static_cast<int>(std::lround(p->tilt_rad * kDegPerRad / m.tilt_deg_per_count));
      return {visca::encode_completion(a, 0, visca::encode_pan_tilt_payload(pc, tc))};
    }
    case visca::CommandKind::zoom_inquiry: {
      auto p = backing_->position();
      if (!p) return {visca::encode_error(a, 0, visca::kNotExecutable)};
      return {visca::encode_completion(a, 0, visca::encode_zoom_payload(p->zoom_position))};
    }
    case visca::CommandKind::version_inquiry:
      return {
          visca::encode_completion(a, 0, visca::encode_version_payload(0x0020, 0x040E, 0x0100, 2))};
    default: return {visca::encode_error(a, 0, visca::kSyntax)};
  }
}

std::vector<Bytes> ViscaEmulator::handle(const Bytes& request) {
  if (!options_.over_ip) return handle_visca(request);
  auto msg = visca::decode_ip(request);
  if (!msg) return {visca::encode_ip(visca::kIpControlReply, 0, Bytes{0x0F, visca::kIpErrMessage})};
  if (msg->type == visca::kIpControl) {
    if (msg->payload.size() == 1 && msg->payload[0] == 0x01) {
      need_sequence_reset_ = false;
      return {visca::encode_ip(visca::kIpControlReply, msg->sequence, Bytes{0x01})};
    }
    return {
        visca::encode_ip(visca::kIpControlReply, msg->sequence, Bytes{0x0F, visca::kIpErrMessage})};
  }
  if (msg->type != visca::kIpCommand && msg->type != visca::kIpInquiry)
    return {
        visca::encode_ip(visca::kIpControlReply, msg->sequence, Bytes{0x0F, visca::kIpErrMessage})};
  if (need_sequence_reset_)
    return {visca::encode_ip(visca::kIpControlReply, msg->sequence,
                             Bytes{0x0F, visca::kIpErrSequence})};
  request_sequence_ = msg->sequence;
  std::vector<Bytes> out;
  for (auto& p : handle_visca(msg->payload))
    out.push_back(visca::encode_ip(visca::kIpReply, msg->sequence, p));
  return out;
}

Bytes ViscaEmulator::unsolicited() {
  if (zoom_socket_ == 0 || !backing_->await_zoom(0.0).ok()) return {};
  Bytes done = visca::encode_completion(address_, zoom_socket_);
  zoom_socket_ = 0;
  return options_.over_ip ? visca::encode_ip(visca::kIpReply, zoom_sequence_, done) : done;
}

std::vector<Bytes> ViscaEmulator::damage(std::vector<Bytes> replies, FaultKind kind) {
  if (!options_.over_ip || replies.empty() || kind != FaultKind::corrupt)
    return Emulator::damage(std::move(replies), kind);
  // Over IP, damage the VISCA payload and keep the header consistent, as a flipped byte inside a
  // datagram with a valid UDP checksum would never arrive: this models a confused camera.
  Bytes& last = replies.back();
  if (last.size() > 8) last[8 + (last.size() - 8 - 1) / 2] = 0xA5;
  return replies;
}

}  // namespace ldv::drivers
