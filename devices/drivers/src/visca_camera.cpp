#include "ldv/drivers/visca_camera.h"

#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>

namespace ldv::drivers {

namespace {
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
template <class TimePoint>
double seconds_left(TimePoint deadline) {
  return std::max(
      0.0, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count());
}
}  // namespace

ViscaCamera::ViscaCamera(std::unique_ptr<Transport> transport, std::unique_ptr<FrameSource> video,
                         std::shared_ptr<Clock> clock, ViscaOptions options)
    : transport_(std::move(transport)),
      video_(std::move(video)),
      clock_(std::move(clock)),
      options_(std::move(options)) {}

ViscaCamera::~ViscaCamera() {
  if (transport_) transport_->close();
}

Result<std::unique_ptr<ViscaCamera>> ViscaCamera::connect(std::unique_ptr<Transport> transport,
                                                          std::unique_ptr<FrameSource> video,
                                                          std::shared_ptr<Clock> clock,
                                                          ViscaOptions options) {
  if (!transport) return Status(StatusCode::invalid_argument, options.name + ": no transport");
  if (options.address < 1 || options.address > 7)
    return Status(StatusCode::invalid_argument, options.name + ": VISCA address must be 1..7");
  std::unique_ptr<ViscaCamera> c(new ViscaCamera(std::move(transport), std::move(video),
                                                 std::move(clock), std::move(options)));
  std::lock_guard lock(c->mutex_);
  if (Status s = c->configure(); !s.ok()) return s;
  return c;
}

Status ViscaCamera::send(const Bytes& packet, bool inquiry) {
  ++stats_.requests;
  if (!options_.over_ip) return transport_->write(packet);
  ++sequence_;
  return transport_->write(
      visca::encode_ip(inquiry ? visca::kIpInquiry : visca::kIpCommand, sequence_, packet));
}

Result<Bytes> ViscaCamera::receive(double timeout_s) {
  if (!options_.over_ip) return reader_.next(*transport_, timeout_s);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    auto d = transport_->read_some(65536, seconds_left(deadline));
    if (!d) return d.status();
    auto m = visca::decode_ip(*d);
    if (!m) return m.status();
    if (m->sequence != sequence_) {
      // The zoom's completion carries the zoom command's number; anything else is a late answer
      // to an earlier attempt.
      if (!(m->type == visca::kIpReply && m->sequence == zoom_sequence_ &&
            take_zoom_reply(m->payload)))
        ++stats_.resyncs;
      continue;
    }
    if (m->type == visca::kIpControlReply) {
      if (m->payload.size() == 2 && m->payload[0] == 0x0F) {
        sequence_error_ = m->payload[1] == visca::kIpErrSequence;
        return Status(
            StatusCode::protocol_error,
            options_.name + ": camera reports " +
                (sequence_error_ ? "an abnormal sequence number" : "an abnormal message type"));
      }
      return m->payload;
    }
    if (m->type != visca::kIpReply)
      return Status(StatusCode::protocol_error,
                    options_.name + ": unexpected VISCA-IP payload type");
    return m->payload;
  }
}

Status ViscaCamera::reset_sequence() {
  sequence_ = 0;
  ++stats_.requests;
  if (Status s = transport_->write(visca::encode_sequence_reset(sequence_)); !s.ok()) return s;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration<double>(options_.link.reply_timeout_s);
  for (;;) {
    auto d = transport_->read_some(65536, seconds_left(deadline));
    if (!d)
      return Status(d.status().code(), options_.name + ": sequence reset: " + d.status().message());
    auto m = visca::decode_ip(*d);
    if (m && m->type == visca::kIpControlReply && m->payload.size() == 1 && m->payload[0] == 0x01) {
      sequence_error_ = false;
      return {};
    }
    ++stats_.resyncs;
  }
}

void ViscaCamera::drain_unsolicited() {
  if (!options_.over_ip) {
    while (auto raw = reader_.next(*transport_, 0.0))
      if (!take_zoom_reply(*raw)) ++stats_.resyncs;
    return;
  }
  for (;;) {
    auto d = transport_->read_some(65536, 0.0);
    if (!d) return;
    auto m = visca::decode_ip(*d);
    if (m && m->type == visca::kIpReply && m->sequence == zoom_sequence_)
      (void)take_zoom_reply(m->payload);
  }
}

bool ViscaCamera::take_zoom_reply(const Bytes& packet) {
  if (zoom_socket_ == 0) return false;
  const auto r = visca::decode_reply(packet);
  if (r.address != options_.address || r.socket != zoom_socket_) return false;
  if (r.kind != visca::ReplyKind::error &&
      !(r.kind == visca::ReplyKind::completion && r.payload.empty()))
    return false;
  zoom_socket_ = 0;
  if (!zoom_pending_) return true;  // late: await_zoom() already read the zoom at its target
  zoom_pending_ = false;
  if (r.kind == visca::ReplyKind::error) {
    ++stats_.device_errors;
    zoom_status_ = visca::error_status(
        r.error_code, options_.name + " [zoom to " + std::to_string(zoom_target_) + "]");
  }
  return true;
}

void ViscaCamera::resync() {
  if (reader_.drain(*transport_, options_.link.drain_quiet_s, options_.link.drain_max_s) > 0)
    ++stats_.resyncs;
}

Status ViscaCamera::configure() {
  resync();
  if (options_.over_ip) {
    // Retry the reset like any request: it is the first packet the camera sees from us.
    Status s;
    for (int i = 0; i <= options_.link.retries; ++i) {
      s = reset_sequence();
      if (s.ok()) break;
      ++stats_.timeouts;
    }
    if (!s.ok()) return s;
  } else {
    // Address set (broadcast): the camera takes address 1 and answers with the next free one.
    Status s;
    for (int i = 0; i <= options_.link.retries; ++i) {
      ++stats_.requests;
      if (s = transport_->write(visca::encode_address_set()); !s.ok()) return s;
      auto r = reader_.next(*transport_, options_.link.reply_timeout_s);
      if (r) {
        const auto reply = visca::decode_reply(*r);
        if (reply.kind == visca::ReplyKind::address_set) {
          s = {};
          break;
        }
        s = Status(StatusCode::protocol_error,
                   options_.name + ": address set answered [" + hex(*r) + "]");
      } else {
        s = r.status();
      }
      resync();
    }
    if (!s.ok())
      return Status(s.code(), options_.name + ": no answer to address set: " + s.message());
  }
  auto v = transact(visca::encode_version_inquiry(options_.address), true,
                    options_.link.reply_timeout_s);
  if (!v) return v.status();
  if (v->size() != 7)
    return Status(StatusCode::protocol_error, options_.name + ": version inquiry answered " +
                                                  std::to_string(v->size()) +
                                                  " bytes (7 expected)");
  const Bytes& p = *v;
  info_.vendor = (p[0] << 8) | p[1];
  info_.model = (p[2] << 8) | p[3];
  info_.rom = (p[4] << 8) | p[5];
  info_.sockets = p[6];
  return {};
}

Result<Bytes> ViscaCamera::attempt(const Bytes& packet, bool inquiry, double timeout_s,
                                   bool ack_only) {
  // Take in what is unsolicited so it is not taken for this request's answer.
  drain_unsolicited();
  if (Status s = send(packet, inquiry); !s.ok()) return s;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  bool acked = inquiry;  // inquiries have no ACK
  int ack_socket = 0;
  for (;;) {
    auto raw = receive(seconds_left(deadline));
    if (!raw) return raw.status();
    const auto reply = visca::decode_reply(*raw);
    if (reply.kind == visca::ReplyKind::malformed)
      return Status(StatusCode::protocol_error,
                    options_.name + ": " + reply.problem + " in reply to [" + hex(packet) + "]");
    if (reply.kind == visca::ReplyKind::address_set) {
      ++stats_.resyncs;
      continue;
    }
    if (reply.address != options_.address) {  // another camera on the daisy chain
      ++stats_.resyncs;
      continue;
    }
    if (take_zoom_reply(*raw)) continue;  // the zoom in travel finished meanwhile
    switch (reply.kind) {
      case visca::ReplyKind::ack:
        if (inquiry) continue;
        acked = true;
        ack_socket = reply.socket;
        if (ack_only) return Bytes{static_cast<std::uint8_t>(reply.socket)};
        continue;
      case visca::ReplyKind::error:
        ++stats_.device_errors;
        return visca::error_status(reply.error_code, options_.name + " [" + hex(packet) + "]");
      case visca::ReplyKind::completion: {
        // An inquiry answers on socket 0 and a command completes on the socket its ACK named;
        // a command whose ACK was lost takes a completion without data.
        const bool ours = inquiry ? reply.socket == 0
                          : acked ? reply.socket == ack_socket
                                  : reply.payload.empty();
        if (!ours) {
          ++stats_.resyncs;
          continue;
        }
        return reply.payload;
      }
      default: continue;
    }
  }
}

Result<Bytes> ViscaCamera::transact(const Bytes& packet, bool inquiry, double timeout_s,
                                    bool ack_only) {
  Status last;
  for (int i = 0; i <= options_.link.retries; ++i) {
    if (i > 0) ++stats_.retries;
    if (options_.over_ip && sequence_error_) {
      if (Status s = reset_sequence(); !s.ok()) {
        last = s;
        ++stats_.timeouts;
        continue;
      }
    }
    auto r = attempt(packet, inquiry, timeout_s, ack_only);
    if (r) {
      if (i > 0) ++stats_.recovered;
      return r;
    }
    last = r.status();
    const auto code = last.code();
    if (code == StatusCode::device_error || code == StatusCode::cancelled) return r;
    if (code == StatusCode::timeout) ++stats_.timeouts;
    if (code == StatusCode::protocol_error) ++stats_.protocol_errors;
    if (code == StatusCode::busy) {  // buffer full: give the camera a moment
      if (clock_) clock_->sleep_for(0.05);
      continue;
    }
    resync();
  }
  ++stats_.failed;
  return Status(last.code(), last.message() + " (after " +
                                 std::to_string(options_.link.retries + 1) + " attempts)");
}

Result<CameraFrame> ViscaCamera::grab(double timeout_s) {
  if (!video_)
    return Status(StatusCode::not_supported, options_.name + ": no video source configured");
  return video_->grab(timeout_s);
}

Status ViscaCamera::move_to(double pan_rad, double tilt_rad) {
  if (!std::isfinite(pan_rad) || !std::isfinite(tilt_rad))
    return {StatusCode::invalid_argument, options_.name + ": move_to with a non-finite angle"};
  const auto& m = options_.model;
  const double pc = std::round(pan_rad * kDegPerRad / m.pan_deg_per_count);
  const double tc = std::round(tilt_rad * kDegPerRad / m.tilt_deg_per_count);
  if (pc < m.pan_min_counts || pc > m.pan_max_counts || tc < m.tilt_min_counts ||
      tc > m.tilt_max_counts)
    return {StatusCode::out_of_range,
            options_.name + ": pan/tilt " + std::to_string(pan_rad) + "/" +
                std::to_string(tilt_rad) + " rad (" + std::to_string(static_cast<long>(pc)) + "/" +
                std::to_string(static_cast<long>(tc)) + " counts) outside [" +
                std::to_string(m.pan_min_counts) + ", " + std::to_string(m.pan_max_counts) +
                "] x [" + std::to_string(m.tilt_min_counts) + ", " +
                std::to_string(m.tilt_max_counts) + "]; not sent"};
  std::lock_guard lock(mutex_);
  auto r = transact(visca::encode_pan_tilt_absolute(options_.address, m.pan_speed, m.tilt_speed,
                                                    static_cast<int>(pc), static_cast<int>(tc)),
                    false, options_.completion_timeout_s);
  return r ? Status{} : r.status();
}

Status ViscaCamera::set_zoom(int zoom_position) {
  if (Status s = start_zoom(zoom_position); !s.ok()) return s;
  return await_zoom(options_.completion_timeout_s);
}

Status ViscaCamera::start_zoom(int zoom_position) {
  const auto& m = options_.model;
  if (zoom_position < m.zoom_min || zoom_position > m.zoom_max)
    return {StatusCode::out_of_range, options_.name + ": zoom " + std::to_string(zoom_position) +
                                          " outside [" + std::to_string(m.zoom_min) + ", " +
                                          std::to_string(m.zoom_max) + "]; not sent"};
  std::lock_guard lock(mutex_);
  // One zoom at a time: a new target once the last one has arrived, so that each completion
  // answers one command.
  if (zoom_pending_) {
    if (Status s = await_zoom_locked(options_.completion_timeout_s); !s.ok()) return s;
  }
  zoom_status_ = {};
  auto r = transact(visca::encode_zoom_direct(options_.address, zoom_position), false,
                    options_.completion_timeout_s, /*ack_only=*/true);
  if (!r) return r.status();
  zoom_socket_ = r->empty() ? 0 : (*r)[0];
  zoom_sequence_ = sequence_;
  zoom_target_ = zoom_position;
  zoom_pending_ = true;
  return {};
}

Status ViscaCamera::await_zoom(double timeout_s) {
  std::lock_guard lock(mutex_);
  return await_zoom_locked(timeout_s);
}

Status ViscaCamera::await_zoom_locked(double timeout_s) {
  const double start_s = clock_ ? clock_->now_s() : 0.0;
  // The wall-clock bound matters only if the clock does not move (a fast clock moves with the
  // polls below).
  const auto wall_deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s + 1.0);
  while (zoom_pending_) {
    drain_unsolicited();
    if (!zoom_pending_) break;
    auto z = zoom_position_locked();  // its replies may bring the completion too
    if (!zoom_pending_) break;
    if (!z) return Status(z.status().code(), "while waiting for the zoom: " + z.status().message());
    if (*z == zoom_target_) {  // there, its completion lost or still on its way
      zoom_pending_ = false;
      break;
    }
    const double waited_s = clock_ ? clock_->now_s() - start_s : 0.0;
    if (waited_s >= timeout_s || std::chrono::steady_clock::now() >= wall_deadline)
      return Status(StatusCode::timeout, options_.name + ": zoom at " + std::to_string(*z) +
                                             ", still travelling to " +
                                             std::to_string(zoom_target_) + " after " +
                                             std::to_string(timeout_s) + " s");
    if (clock_)
      clock_->sleep_for(options_.zoom_poll_s);
    else
      std::this_thread::sleep_for(std::chrono::duration<double>(options_.zoom_poll_s));
  }
  Status s = zoom_status_;
  zoom_status_ = {};
  return s;
}

Result<int> ViscaCamera::zoom_position_locked() {
  auto z =
      transact(visca::encode_zoom_inquiry(options_.address), true, options_.link.reply_timeout_s);
  if (!z) return z.status();
  auto zoom = visca::decode_zoom_payload(*z);
  if (!zoom)
    return Status(StatusCode::protocol_error,
                  options_.name + ": zoom inquiry answered [" + hex(*z) + "]");
  return *zoom;
}

Result<PtzPosition> ViscaCamera::position() {
  std::lock_guard lock(mutex_);
  auto pt = transact(visca::encode_pan_tilt_inquiry(options_.address), true,
                     options_.link.reply_timeout_s);
  if (!pt) return pt.status();
  auto pos = visca::decode_pan_tilt_payload(*pt);
  if (!pos)
    return Status(StatusCode::protocol_error,
                  options_.name + ": pan/tilt inquiry answered [" + hex(*pt) + "]");
  auto zoom = zoom_position_locked();
  if (!zoom) return zoom.status();
  PtzPosition p;
  p.pan_rad = pos->first * options_.model.pan_deg_per_count / kDegPerRad;
  p.tilt_rad = pos->second * options_.model.tilt_deg_per_count / kDegPerRad;
  p.zoom_position = *zoom;
  return p;
}

Result<PtzLimits> ViscaCamera::limits() {
  const auto& m = options_.model;
  PtzLimits l;
  l.pan_min_rad = m.pan_min_counts * m.pan_deg_per_count / kDegPerRad;
  l.pan_max_rad = m.pan_max_counts * m.pan_deg_per_count / kDegPerRad;
  l.tilt_min_rad = m.tilt_min_counts * m.tilt_deg_per_count / kDegPerRad;
  l.tilt_max_rad = m.tilt_max_counts * m.tilt_deg_per_count / kDegPerRad;
  l.zoom_min = m.zoom_min;
  l.zoom_max = m.zoom_max;
  if (video_) {
    l.width_px = video_->width_px();
    l.height_px = video_->height_px();
    l.frame_period_s = video_->frame_period_s();
  }
  return l;
}

ViscaInfo ViscaCamera::info() const {
  std::lock_guard lock(mutex_);
  return info_;
}

LinkStats ViscaCamera::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::string ViscaCamera::transport_description() const {
  std::lock_guard lock(mutex_);
  return transport_->describe() + (options_.over_ip ? " (VISCA over IP)" : " (VISCA)");
}

}  // namespace ldv::drivers
