#include "ldv/drivers/ptu_driver.h"

#include <chrono>
#include <cmath>
#include <numbers>

namespace ldv::drivers {

namespace {

constexpr double kArcsecPerRad = 180.0 * 3600.0 / std::numbers::pi;

std::string trim_copy(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r' || s.back() == '\n')) s.pop_back();
  return s;
}

}  // namespace

PtuDriver::PtuDriver(std::unique_ptr<Transport> transport, std::shared_ptr<Clock> clock,
                     PtuDriverOptions options)
    : transport_(std::move(transport)), clock_(std::move(clock)), options_(std::move(options)) {}

PtuDriver::~PtuDriver() {
  if (transport_) transport_->close();
}

Result<std::unique_ptr<PtuDriver>> PtuDriver::connect(std::unique_ptr<Transport> transport,
                                                      std::shared_ptr<Clock> clock,
                                                      PtuDriverOptions options) {
  if (!transport) return Status(StatusCode::invalid_argument, options.name + ": no transport");
  std::unique_ptr<PtuDriver> d(
      new PtuDriver(std::move(transport), std::move(clock), std::move(options)));
  std::lock_guard lock(d->mutex_);
  if (Status s = d->configure(); !s.ok()) return s;
  return d;
}

Status PtuDriver::configure() {
  configuring_ = true;
  // A TCP unit greets with a banner; a serial one may hold stale bytes. Skip both.
  stats_.resyncs += reader_.drain(*transport_, 0.1, 0.5) > 0 ? 1 : 0;
  auto run = [&](const char* op, Expect e) { return transact(ptu::encode(op), e); };
  Status result;
  do {
    if (auto r = run("ED", Expect::ok); !r) {
      result = r.status();
      break;
    }
    if (auto r = run("FT", Expect::ok); !r) {
      result = r.status();
      break;
    }
    if (auto r = run("CI", Expect::ok); !r && r.status().code() != StatusCode::device_error) {
      result = r.status();
      break;
    }
    auto v = run("V", Expect::text);
    if (!v) {
      result = v.status();
      break;
    }
    info_.version = v->text;
    auto pr = run("PR", Expect::real), tr = run("TR", Expect::real);
    if (!pr) {
      result = pr.status();
      break;
    }
    if (!tr) {
      result = tr.status();
      break;
    }
    if (!(pr->real > 0) || !(tr->real > 0)) {
      result = Status(StatusCode::protocol_error, options_.name + ": resolution must be positive");
      break;
    }
    info_.pan_resolution_arcsec = pr->real;
    info_.tilt_resolution_arcsec = tr->real;
    auto pn = run("PN", Expect::count), px = run("PX", Expect::count);
    auto tn = run("TN", Expect::count), tx = run("TX", Expect::count);
    for (auto* r : {&pn, &px, &tn, &tx})
      if (!*r) result = r->status();
    if (!result.ok()) break;
    info_.pan_min = pn->count;
    info_.pan_max = px->count;
    info_.tilt_min = tn->count;
    info_.tilt_max = tx->count;
    if (info_.pan_min > info_.pan_max || info_.tilt_min > info_.tilt_max) {
      result = Status(StatusCode::protocol_error, options_.name + ": limits reported min > max");
      break;
    }
    // Upper speed limits are optional on older firmware.
    if (auto pu = run("PU", Expect::count)) info_.pan_upper_speed = pu->count;
    if (auto tu = run("TU", Expect::count)) info_.tilt_upper_speed = tu->count;
    auto pp = run("PP", Expect::count), tp = run("TP", Expect::count);
    if (!pp) {
      result = pp.status();
      break;
    }
    if (!tp) {
      result = tp.status();
      break;
    }
    commanded_pan_ = pp->count;
    commanded_tilt_ = tp->count;
  } while (false);
  configuring_ = false;
  return result;
}

void PtuDriver::absorb_pending() {
  // Anything already waiting before we send is unsolicited: limit notices, or a late reply.
  for (;;) {
    auto line = reader_.next(*transport_, 0.0);
    if (!line) break;
    const auto reply = ptu::decode_line(to_string(*line));
    if (reply.limit != ptu::LimitEvent::none) ++stats_.limit_events;
    if (!reply.limit_only()) ++stats_.resyncs;
  }
}

Result<PtuDriver::Answer> PtuDriver::attempt(const std::string& command, Expect expect,
                                             double timeout_s) {
  absorb_pending();
  ++stats_.requests;
  if (Status s = transport_->write(command); !s.ok()) return s;
  const std::string sent = trim_copy(command);
  auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const double left =
        std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    auto frame = reader_.next(*transport_, std::max(0.0, left));
    if (!frame) return frame.status();
    std::string line = to_string(*frame);
    // With echo still on, the unit repeats the command in front of its reply.
    if (line.rfind(sent, 0) == 0) line.erase(0, sent.size());
    const auto reply = ptu::decode_line(line);
    if (reply.limit != ptu::LimitEvent::none) ++stats_.limit_events;
    if (reply.kind == ptu::ReplyKind::noise) {
      if (reply.text == "<unprintable>")
        return Status(StatusCode::protocol_error,
                      options_.name + ": garbled reply [" + hex(*frame) + "] to '" + sent + "'");
      if (!reply.text.empty()) ++stats_.resyncs;
      continue;  // banner, echo or an empty line: wait for the real reply
    }
    if (reply.kind == ptu::ReplyKind::error) {
      ++stats_.device_errors;
      const bool limit = reply.text.find("xceed") != std::string::npos ||
                         reply.text.find("imit") != std::string::npos;
      return Status(limit ? StatusCode::out_of_range : StatusCode::device_error,
                    options_.name + ": reply '! " + reply.text + "' to '" + sent + "'");
    }
    Answer a;
    a.text = reply.text;
    auto mismatch = [&](const char* wanted) {
      return Status(StatusCode::protocol_error, options_.name + ": reply '" + trim_copy(line) +
                                                    "' to '" + sent + "' is not " + wanted);
    };
    switch (expect) {
      case Expect::ok: return a;  // "* anything" is an acknowledgement too
      case Expect::text:
        if (reply.kind != ptu::ReplyKind::value) return mismatch("a value");
        return a;
      case Expect::count: {
        auto c = ptu::parse_count(reply.text);
        if (reply.kind != ptu::ReplyKind::value || !c) return mismatch("an integer");
        a.count = *c;
        return a;
      }
      case Expect::real: {
        auto v = ptu::parse_real(reply.text);
        if (reply.kind != ptu::ReplyKind::value || !v) return mismatch("a number");
        a.real = *v;
        return a;
      }
    }
    return a;
  }
}

Result<PtuDriver::Answer> PtuDriver::transact(const std::string& command, Expect expect,
                                              double timeout_s) {
  if (timeout_s <= 0.0) timeout_s = options_.link.reply_timeout_s;
  Status last;
  for (int i = 0; i <= options_.link.retries; ++i) {
    if (i > 0) ++stats_.retries;
    if (!transport_->is_open()) {
      if (Status s = transport_->reopen(); !s.ok()) {
        last = s;
        continue;
      }
      ++stats_.reconnects;
      reader_.clear();
      if (!configuring_) {
        // A reconnected unit starts with echo on and verbose feedback again.
        configuring_ = true;
        (void)attempt(ptu::encode("ED"), Expect::ok, options_.link.reply_timeout_s);
        (void)attempt(ptu::encode("FT"), Expect::ok, options_.link.reply_timeout_s);
        configuring_ = false;
      }
    }
    auto r = attempt(command, expect, timeout_s);
    if (r) {
      if (i > 0) ++stats_.recovered;
      return r;
    }
    last = r.status();
    const auto code = last.code();
    if (code == StatusCode::device_error || code == StatusCode::out_of_range) return r;
    if (code == StatusCode::timeout) ++stats_.timeouts;
    if (code == StatusCode::protocol_error) ++stats_.protocol_errors;
    if (code == StatusCode::disconnected) {
      transport_->close();
      continue;
    }
    if (reader_.drain(*transport_, options_.link.drain_quiet_s, options_.link.drain_max_s) > 0)
      ++stats_.resyncs;
  }
  ++stats_.failed;
  return Status(last.code(), last.message() + " (after " +
                                 std::to_string(options_.link.retries + 1) + " attempts)");
}

Result<PtuLimits> PtuDriver::limits() {
  std::lock_guard lock(mutex_);
  PtuLimits l;
  const double pr = info_.pan_resolution_arcsec / kArcsecPerRad;
  const double tr = info_.tilt_resolution_arcsec / kArcsecPerRad;
  l.pan_min_rad = static_cast<double>(info_.pan_min) * pr;
  l.pan_max_rad = static_cast<double>(info_.pan_max) * pr;
  l.tilt_min_rad = static_cast<double>(info_.tilt_min) * tr;
  l.tilt_max_rad = static_cast<double>(info_.tilt_max) * tr;
  l.pan_resolution_rad = pr;
  l.tilt_resolution_rad = tr;
  if (info_.pan_upper_speed > 0 && info_.tilt_upper_speed > 0)
    l.max_speed_rad_s = std::min(static_cast<double>(info_.pan_upper_speed) * pr,
                                 static_cast<double>(info_.tilt_upper_speed) * tr);
  return l;
}

Status PtuDriver::check_target(long pan_counts, long tilt_counts, double pan_rad,
                               double tilt_rad) const {
  if (pan_counts < info_.pan_min || pan_counts > info_.pan_max)
    return {StatusCode::out_of_range, options_.name + ": pan " + std::to_string(pan_rad) +
                                          " rad (" + std::to_string(pan_counts) +
                                          " counts) outside the unit's limits [" +
                                          std::to_string(info_.pan_min) + ", " +
                                          std::to_string(info_.pan_max) + "]; not sent"};
  if (tilt_counts < info_.tilt_min || tilt_counts > info_.tilt_max)
    return {StatusCode::out_of_range, options_.name + ": tilt " + std::to_string(tilt_rad) +
                                          " rad (" + std::to_string(tilt_counts) +
                                          " counts) outside the unit's limits [" +
                                          std::to_string(info_.tilt_min) + ", " +
                                          std::to_string(info_.tilt_max) + "]; not sent"};
  return {};
}

Status PtuDriver::move_to(double pan_rad, double tilt_rad) {
  if (!std::isfinite(pan_rad) || !std::isfinite(tilt_rad))
    return {StatusCode::invalid_argument, options_.name + ": move_to with a non-finite angle"};
  std::lock_guard lock(mutex_);
  const double pr = info_.pan_resolution_arcsec / kArcsecPerRad;
  const double tr = info_.tilt_resolution_arcsec / kArcsecPerRad;
  const double pc = std::round(pan_rad / pr), tc = std::round(tilt_rad / tr);
  if (std::abs(pc) > 1e9 || std::abs(tc) > 1e9)
    return {StatusCode::out_of_range, options_.name + ": target far outside the limits; not sent"};
  const long pan_counts = static_cast<long>(pc), tilt_counts = static_cast<long>(tc);
  if (Status s = check_target(pan_counts, tilt_counts, pan_rad, tilt_rad); !s.ok()) return s;
  if (auto r = transact(ptu::encode(ptu::kPanPosition, pan_counts), Expect::ok); !r)
    return r.status();
  commanded_pan_ = pan_counts;
  auto r = transact(ptu::encode(ptu::kTiltPosition, tilt_counts), Expect::ok);
  if (!r) return r.status();
  commanded_tilt_ = tilt_counts;
  return {};
}

Status PtuDriver::move_by(double delta_pan_rad, double delta_tilt_rad) {
  if (!std::isfinite(delta_pan_rad) || !std::isfinite(delta_tilt_rad))
    return {StatusCode::invalid_argument, options_.name + ": move_by with a non-finite angle"};
  double pan = 0, tilt = 0;
  {
    std::lock_guard lock(mutex_);
    // Relative moves go out as absolute ones from the commanded position: a retried absolute
    // command is harmless where a retried offset would move twice.
    pan = static_cast<double>(commanded_pan_) * info_.pan_resolution_arcsec / kArcsecPerRad;
    tilt = static_cast<double>(commanded_tilt_) * info_.tilt_resolution_arcsec / kArcsecPerRad;
  }
  return move_to(pan + delta_pan_rad, tilt + delta_tilt_rad);
}

Status PtuDriver::set_speed(double pan_rad_s, double tilt_rad_s) {
  if (!(pan_rad_s > 0) || !(tilt_rad_s > 0) || !std::isfinite(pan_rad_s) ||
      !std::isfinite(tilt_rad_s))
    return {StatusCode::invalid_argument, options_.name + ": speeds must be positive and finite"};
  std::lock_guard lock(mutex_);
  long ps = std::lround(pan_rad_s / (info_.pan_resolution_arcsec / kArcsecPerRad));
  long ts = std::lround(tilt_rad_s / (info_.tilt_resolution_arcsec / kArcsecPerRad));
  if ((info_.pan_upper_speed > 0 && ps > info_.pan_upper_speed) ||
      (info_.tilt_upper_speed > 0 && ts > info_.tilt_upper_speed))
    return {StatusCode::out_of_range,
            options_.name + ": speed " + std::to_string(ps) + "/" + std::to_string(ts) +
                " counts/s above the unit's upper speed " + std::to_string(info_.pan_upper_speed) +
                "/" + std::to_string(info_.tilt_upper_speed) + "; not sent"};
  ps = std::max(ps, 1L);
  ts = std::max(ts, 1L);
  if (auto r = transact(ptu::encode(ptu::kPanSpeed, ps), Expect::ok); !r) return r.status();
  if (auto r = transact(ptu::encode(ptu::kTiltSpeed, ts), Expect::ok); !r) return r.status();
  return {};
}

Status PtuDriver::await_motion(double timeout_s) {
  if (!(timeout_s > 0))
    return {StatusCode::invalid_argument, options_.name + ": await timeout must be > 0"};
  std::lock_guard lock(mutex_);
  // In fast-clock mode the far end finishes at once; with real hardware the slew takes real time.
  const double wait_s = (clock_ && clock_->is_fast() ? options_.link.reply_timeout_s : timeout_s) +
                        options_.await_margin_s;
  auto r = transact(ptu::encode(ptu::kAwait), Expect::ok, wait_s);
  return r ? Status{} : r.status();
}

Status PtuDriver::halt() {
  std::lock_guard lock(mutex_);
  auto r = transact(ptu::encode(ptu::kHalt), Expect::ok);
  return r ? Status{} : r.status();
}

Result<geom::PanTilt> PtuDriver::position() {
  std::lock_guard lock(mutex_);
  auto p = transact(ptu::encode(ptu::kPanPosition), Expect::count);
  if (!p) return p.status();
  auto t = transact(ptu::encode(ptu::kTiltPosition), Expect::count);
  if (!t) return t.status();
  return geom::PanTilt{
      static_cast<double>(p->count) * info_.pan_resolution_arcsec / kArcsecPerRad,
      static_cast<double>(t->count) * info_.tilt_resolution_arcsec / kArcsecPerRad};
}

PtuInfo PtuDriver::info() const {
  std::lock_guard lock(mutex_);
  return info_;
}

LinkStats PtuDriver::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::string PtuDriver::transport_description() const {
  std::lock_guard lock(mutex_);
  return transport_->describe();
}

}  // namespace ldv::drivers
