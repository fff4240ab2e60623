#include "ldv/drivers/emulators/ptu_emulator.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "ldv/drivers/ptu_codec.h"

namespace ldv::drivers {

namespace {
constexpr double kArcsecPerRad = 180.0 * 3600.0 / std::numbers::pi;
}

Result<std::unique_ptr<PtuEmulator>> PtuEmulator::create(std::shared_ptr<PanTiltUnit> backing,
                                                         std::unique_ptr<Transport> transport,
                                                         std::shared_ptr<Clock> clock,
                                                         PtuEmulatorOptions options) {
  if (!backing || !transport)
    return Status(StatusCode::invalid_argument, "PTU emulator: no backing unit or transport");
  auto limits = backing->limits();
  if (!limits) return limits.status();
  std::unique_ptr<PtuEmulator> e(new PtuEmulator(std::move(backing), std::move(transport),
                                                 std::move(clock), std::move(options), *limits));
  e->start();
  return e;
}

PtuEmulator::PtuEmulator(std::shared_ptr<PanTiltUnit> backing, std::unique_ptr<Transport> transport,
                         std::shared_ptr<Clock> clock, PtuEmulatorOptions options, PtuLimits limits)
    : Emulator("PTU emulator", std::move(transport), std::move(clock), options.faults,
               options.link_baud),
      backing_(std::move(backing)),
      options_(std::move(options)) {
  // The unit reports its resolution with 4 decimals; use exactly what it reports.
  const double res = limits.pan_resolution_rad > 0 ? limits.pan_resolution_rad * kArcsecPerRad
                                                   : options_.default_resolution_arcsec;
  res_arcsec_ = std::round(res * 1e4) / 1e4;
  const double r = res_arcsec_ / kArcsecPerRad;
  pan_min_ = static_cast<long>(std::ceil(limits.pan_min_rad / r - 1e-9));
  pan_max_ = static_cast<long>(std::floor(limits.pan_max_rad / r + 1e-9));
  tilt_min_ = static_cast<long>(std::ceil(limits.tilt_min_rad / r - 1e-9));
  tilt_max_ = static_cast<long>(std::floor(limits.tilt_max_rad / r + 1e-9));
  upper_speed_ = static_cast<long>(std::floor(limits.max_speed_rad_s / r));
  pan_speed_ = tilt_speed_ = upper_speed_;
  if (auto p = backing_->position()) {
    pan_target_ = std::lround(p->pan_rad / r);
    tilt_target_ = std::lround(p->tilt_rad / r);
  }
  if (auto* tcp = dynamic_cast<TcpServer*>(&this->transport()))
    tcp->set_on_connect("PTU-D46 emulator ready\r\n" + options_.version + "\r\n");
}

PtuEmulator::~PtuEmulator() {
  stop();
}

void PtuEmulator::inject_limit_notice(bool pan) {
  std::lock_guard lock(state_mutex_);
  pending_notice_ += pan ? "!P\r\n" : "!T\r\n";
}

Bytes PtuEmulator::unsolicited() {
  Bytes b = to_bytes(pending_notice_);
  pending_notice_.clear();
  return b;
}

void PtuEmulator::on_connect() {
  echo_ = true;
  terse_ = false;
}

std::optional<Bytes> PtuEmulator::next_request(Bytes& buffer) {
  // Commands end with a space, CR or LF; empty tokens (CR LF pairs) are skipped.
  for (;;) {
    std::size_t i = 0;
    while (i < buffer.size() && buffer[i] != ' ' && buffer[i] != '\r' && buffer[i] != '\n') ++i;
    if (i == buffer.size()) return std::nullopt;
    Bytes token(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(i));
    buffer.erase(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(i + 1));
    if (!token.empty()) return token;
  }
}

std::string PtuEmulator::value(const std::string& verbose_prefix, const std::string& v) const {
  return terse_ ? "* " + v : "* " + verbose_prefix + v;
}

std::string PtuEmulator::move_axis(bool pan, long counts) {
  const long lo = pan ? pan_min_ : tilt_min_, hi = pan ? pan_max_ : tilt_max_;
  if (counts < lo || counts > hi)
    return pan ? "! Maximum allowable Pan position exceeded"
               : "! Maximum allowable Tilt position exceeded";
  const double r = res_arcsec_ / kArcsecPerRad;
  const long pan_c = pan ? counts : pan_target_, tilt_c = pan ? tilt_target_ : counts;
  if (Status s = backing_->move_to(static_cast<double>(pan_c) * r, static_cast<double>(tilt_c) * r);
      !s.ok())
    return "! " + s.message();
  pan_target_ = pan_c;
  tilt_target_ = tilt_c;
  return "*";
}

std::string PtuEmulator::reply_for(const std::string& token) {
  const auto c = ptu::decode_command(token);
  if (c.malformed) return c.op.empty() ? "! Illegal command" : "! Illegal argument";
  const double r = res_arcsec_ / kArcsecPerRad;
  const auto& op = c.op;
  const bool query = !c.argument.has_value();
  if (op == "ED") {
    echo_ = false;
    return "*";
  }
  if (op == "EE") {
    echo_ = true;
    return "*";
  }
  if (op == "FT") {
    terse_ = true;
    return "*";
  }
  if (op == "FV") {
    terse_ = false;
    return "*";
  }
  if (op == "CI" || op == "I") return "*";
  if (op == "V") return "* " + options_.version;
  if (op == "PR" || op == "TR") {
    char b[32];
    std::snprintf(b, sizeof b, "%.4f", res_arcsec_);
    return value("", std::string(b) + (terse_ ? "" : " seconds arc per position"));
  }
  if (op == "PN") return value("Minimum Pan position is ", std::to_string(pan_min_));
  if (op == "PX") return value("Maximum Pan position is ", std::to_string(pan_max_));
  if (op == "TN") return value("Minimum Tilt position is ", std::to_string(tilt_min_));
  if (op == "TX") return value("Maximum Tilt position is ", std::to_string(tilt_max_));
  if (op == "PU") return value("Maximum Pan speed is ", std::to_string(upper_speed_));
  if (op == "TU") return value("Maximum Tilt speed is ", std::to_string(upper_speed_));
  if (op == "PP" || op == "TP") {
    const bool pan = op == "PP";
    if (query) {
      auto p = backing_->position();
      if (!p) return "! " + p.status().message();
      const long v = std::lround((pan ? p->pan_rad : p->tilt_rad) / r);
      return value(pan ? "Current Pan position is " : "Current Tilt position is ",
                   std::to_string(v));
    }
    return move_axis(pan, *c.argument);
  }
  if (op == "PO" || op == "TO") {
    if (query) return "! Illegal argument";
    const bool pan = op == "PO";
    return move_axis(pan, (pan ? pan_target_ : tilt_target_) + *c.argument);
  }
  if (op == "PS" || op == "TS") {
    const bool pan = op == "PS";
    long& speed = pan ? pan_speed_ : tilt_speed_;
    if (query)
      return value(pan ? "Target Pan speed is " : "Target Tilt speed is ", std::to_string(speed));
    if (*c.argument <= 0 || *c.argument > upper_speed_) return "! Illegal argument";
    speed = *c.argument;
    if (Status s = backing_->set_speed(static_cast<double>(pan_speed_) * r,
                                       static_cast<double>(tilt_speed_) * r);
        !s.ok())
      return "! " + s.message();
    return "*";
  }
  if (op == "PA" || op == "TA") return query ? value("Acceleration is ", "2000") : "*";
  if (op == "A") {
    Status s = backing_->await_motion(60.0);
    return s.ok() ? "*" : "! " + s.message();
  }
  if (op == "H") {
    Status s = backing_->halt();
    if (auto p = backing_->position()) {
      pan_target_ = std::lround(p->pan_rad / r);
      tilt_target_ = std::lround(p->tilt_rad / r);
    }
    return s.ok() ? "*" : "! " + s.message();
  }
  if (op == "R") {
    std::string a = move_axis(true, 0);
    if (a == "*") a = move_axis(false, 0);
    if (a == "*") (void)backing_->await_motion(60.0);
    return a;
  }
  return "! Illegal command";
}

std::vector<Bytes> PtuEmulator::handle(const Bytes& request) {
  const std::string token = to_string(request);
  std::string out;
  if (echo_) out = token + " ";
  out += reply_for(token) + "\r\n";
  return {to_bytes(out)};
}

}  // namespace ldv::drivers
