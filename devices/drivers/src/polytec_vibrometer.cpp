#include "ldv/drivers/polytec_vibrometer.h"

#include <chrono>
#include <cmath>

namespace ldv::drivers {

namespace {
std::string strip(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}
}  // namespace

PolytecVibrometer::PolytecVibrometer(std::unique_ptr<Transport> transport,
                                     std::shared_ptr<Clock> clock, PolytecOptions options)
    : transport_(std::move(transport)), clock_(std::move(clock)), options_(std::move(options)) {}

PolytecVibrometer::~PolytecVibrometer() {
  if (transport_) transport_->close();
}

Result<std::unique_ptr<PolytecVibrometer>> PolytecVibrometer::connect(
    std::unique_ptr<Transport> transport, std::shared_ptr<Clock> clock, PolytecOptions options) {
  if (!transport) return Status(StatusCode::invalid_argument, options.name + ": no transport");
  std::unique_ptr<PolytecVibrometer> d(
      new PolytecVibrometer(std::move(transport), std::move(clock), std::move(options)));
  std::lock_guard lock(d->mutex_);
  if (Status s = d->configure(); !s.ok()) return s;
  return d;
}

Status PolytecVibrometer::configure() {
  // Echo and acknowledgement state are unknown until set: send both blind, let whatever they
  // produce (echoes, acks) pass, then check with Get that they took.
  reader_.drain(*transport_, 0.05, 0.3);
  for (const auto& r : {polytec::set("Interface", "Echo", {"Off"}),
                        polytec::set("Interface", "Acknowledge", {"On"})}) {
    ++stats_.requests;
    ++commands_sent_;
    if (Status s = transport_->write(polytec::encode(r)); !s.ok()) return s;
  }
  reader_.drain(*transport_, 0.1, options_.link.drain_max_s);
  auto echo = transact(polytec::get("Interface", "Echo"));
  if (!echo) return echo.status();
  if (*echo != "Off")
    return {StatusCode::device_error,
            options_.name + ": echo still '" + *echo + "' after Set,Interface,0,Echo,Off"};
  auto name = transact(polytec::get_dev_info("Controller", "Name"));
  if (!name) return name.status();
  info_.controller_name = *name;
  auto focus = transact(polytec::get_dev_info("SensorHead", "Focus"));
  if (!focus) return focus.status();
  auto fr = polytec::parse_int_pair(*focus);
  if (!fr || fr->first > fr->second)
    return {StatusCode::protocol_error,
            options_.name + ": focus range '" + *focus + "' is not 'min,max'"};
  info_.focus = FocusRange{fr->first, fr->second};
  auto level = transact(polytec::get_dev_info("SignalLevel", "Value"));
  if (!level) return level.status();
  auto lr = polytec::parse_int_pair(*level);
  if (!lr || lr->second <= 0)
    return {StatusCode::protocol_error,
            options_.name + ": signal level range '" + *level + "' is not 'min,max'"};
  info_.level_full_scale = lr->second;
  auto ranges = transact(polytec::get_dev_info("VeloDec", "Range", options_.velocity_decoder));
  if (!ranges) return ranges.status();
  std::string list = *ranges;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t at = list.find(',', start);
    const std::string item =
        list.substr(start, at == std::string::npos ? std::string::npos : at - start);
    if (auto v = polytec::parse_velocity_range(item))
      info_.velocity_ranges_mm_s_per_v.push_back(*v);
    if (at == std::string::npos) break;
    start = at + 1;
  }
  if (info_.velocity_ranges_mm_s_per_v.empty())
    return {StatusCode::protocol_error,
            options_.name + ": velocity ranges '" + list + "' list no 'N mm/s/V'"};
  return {};
}

Result<std::string> PolytecVibrometer::attempt(const std::string& line, bool is_set) {
  // Anything waiting before we send is stale (a late reply to an abandoned attempt).
  while (reader_.next(*transport_, 0.0)) ++stats_.resyncs;
  ++stats_.requests;
  ++commands_sent_;
  if (Status s = transport_->write(line); !s.ok()) return s;
  const std::string sent = strip(line);
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration<double>(options_.link.reply_timeout_s);
  for (;;) {
    const double left = std::max(
        0.0, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count());
    auto frame = reader_.next(*transport_, left);
    if (!frame) return frame.status();
    const auto reply = polytec::decode_reply(to_string(*frame), sent);
    switch (reply.kind) {
      case polytec::ReplyKind::echo:
      case polytec::ReplyKind::empty: ++stats_.resyncs; continue;
      case polytec::ReplyKind::error:
        if (reply.text == "<unprintable reply>")
          return Status(StatusCode::protocol_error,
                        options_.name + ": garbled reply [" + hex(*frame) + "] to '" + sent + "'");
        ++stats_.device_errors;
        return Status(StatusCode::device_error,
                      options_.name + ": reply '" + reply.text + "' to '" + sent + "'");
      case polytec::ReplyKind::ack:
        if (!is_set)
          return Status(StatusCode::protocol_error,
                        options_.name + ": acknowledgement instead of a value for '" + sent + "'");
        return reply.text;
      case polytec::ReplyKind::value:
        if (is_set)
          return Status(StatusCode::protocol_error, options_.name + ": reply '" + reply.text +
                                                        "' to '" + sent +
                                                        "' is not an acknowledgement");
        return reply.text;
    }
  }
}

Result<std::string> PolytecVibrometer::transact(const polytec::Request& request) {
  const std::string line = polytec::encode(request);
  const bool is_set = request.verb == "Set";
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
    }
    auto r = attempt(line, is_set);
    if (r) {
      if (i > 0) ++stats_.recovered;
      return r;
    }
    last = r.status();
    const auto code = last.code();
    if (code == StatusCode::device_error) return r;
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

Result<int> PolytecVibrometer::get_int(const std::string& device, const std::string& property) {
  auto r = transact(polytec::get(device, property));
  if (!r) return r.status();
  auto v = polytec::parse_int(*r);
  if (!v)
    return Status(StatusCode::protocol_error, options_.name + ": reply '" + *r + "' to 'Get," +
                                                  device + ",0," + property +
                                                  "' is not an integer");
  return *v;
}

Result<FocusRange> PolytecVibrometer::focus_range() {
  std::lock_guard lock(mutex_);
  return info_.focus;
}

Result<int> PolytecVibrometer::focus_step() {
  std::lock_guard lock(mutex_);
  // The controller caches the head's state; StatusUpdate refreshes it before the read.
  if (auto r = transact(polytec::set("SensorHead", "StatusUpdate", {})); !r) return r.status();
  return get_int("SensorHead", "Focus");
}

Status PolytecVibrometer::set_focus_step(int step) {
  std::lock_guard lock(mutex_);
  if (step < info_.focus.min_step || step > info_.focus.max_step)
    return {StatusCode::out_of_range, options_.name + ": focus step " + std::to_string(step) +
                                          " outside [" + std::to_string(info_.focus.min_step) +
                                          ", " + std::to_string(info_.focus.max_step) +
                                          "]; not sent"};
  auto r = transact(polytec::set("SensorHead", "Focus", {std::to_string(step)}));
  return r ? Status{} : r.status();
}

Status PolytecVibrometer::start_autofocus(AutofocusSpan span) {
  std::lock_guard lock(mutex_);
  if (auto r = transact(polytec::set("SensorHead", "AutoFocusSpan", {polytec::format_span(span)}));
      !r)
    return r.status();
  auto r = transact(polytec::set("SensorHead", "AutoFocus", {"Search"}));
  return r ? Status{} : r.status();
}

Status PolytecVibrometer::start_autofocus_area(int min_step, int max_step) {
  std::lock_guard lock(mutex_);
  if (min_step > max_step || min_step < info_.focus.min_step || max_step > info_.focus.max_step)
    return {StatusCode::out_of_range,
            options_.name + ": autofocus area [" + std::to_string(min_step) + ", " +
                std::to_string(max_step) + "] not inside [" + std::to_string(info_.focus.min_step) +
                ", " + std::to_string(info_.focus.max_step) + "]; not sent"};
  if (auto r = transact(polytec::set("SensorHead", "AutoFocusArea",
                                     {std::to_string(min_step), std::to_string(max_step)}));
      !r)
    return r.status();
  auto r = transact(polytec::set("SensorHead", "AutoFocus", {"Search"}));
  return r ? Status{} : r.status();
}

Result<AutofocusStatus> PolytecVibrometer::autofocus_status() {
  std::lock_guard lock(mutex_);
  auto r = transact(polytec::get("SensorHead", "AutoFocusResult"));
  if (!r) return r.status();
  auto st = polytec::parse_autofocus_result(*r);
  if (!st)
    return Status(StatusCode::protocol_error,
                  options_.name + ": autofocus result '" + *r + "' not understood");
  AutofocusStatus s;
  s.state = *st;
  s.progress = *st == AutofocusState::found || *st == AutofocusState::failed ? 1.0 : 0.0;
  return s;
}

Result<int> PolytecVibrometer::signal_level() {
  std::lock_guard lock(mutex_);
  return get_int("SignalLevel", "Value");
}

Result<int> PolytecVibrometer::signal_level_full_scale() {
  std::lock_guard lock(mutex_);
  return info_.level_full_scale;
}

Status PolytecVibrometer::set_laser(bool on) {
  std::lock_guard lock(mutex_);
  auto r = transact(polytec::set("SensorHead", "Laser", {on ? "1" : "0"}));
  return r ? Status{} : r.status();
}

Result<bool> PolytecVibrometer::laser_on() {
  std::lock_guard lock(mutex_);
  auto v = get_int("SensorHead", "Laser");
  if (!v) return v.status();
  return *v != 0;
}

Status PolytecVibrometer::set_velocity_range(double mm_s_per_v) {
  std::lock_guard lock(mutex_);
  bool known = false;
  for (double r : info_.velocity_ranges_mm_s_per_v)
    known = known || std::abs(r - mm_s_per_v) < 1e-9;
  if (!known)
    return {StatusCode::out_of_range, options_.name + ": velocity range " +
                                          polytec::format_velocity_range(mm_s_per_v) +
                                          " is not one the decoder offers; not sent"};
  auto r = transact(polytec::set("VeloDec", "Range", {polytec::format_velocity_range(mm_s_per_v)},
                                 options_.velocity_decoder));
  return r ? Status{} : r.status();
}

Result<double> PolytecVibrometer::velocity_range() {
  std::lock_guard lock(mutex_);
  auto r = transact(polytec::get("VeloDec", "Range", options_.velocity_decoder));
  if (!r) return r.status();
  auto v = polytec::parse_velocity_range(*r);
  if (!v)
    return Status(StatusCode::protocol_error,
                  options_.name + ": velocity range '" + *r + "' not understood");
  return *v;
}

PolytecInfo PolytecVibrometer::info() const {
  std::lock_guard lock(mutex_);
  return info_;
}

LinkStats PolytecVibrometer::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::string PolytecVibrometer::transport_description() const {
  std::lock_guard lock(mutex_);
  return transport_->describe();
}

}  // namespace ldv::drivers
