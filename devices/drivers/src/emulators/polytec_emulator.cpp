#include "ldv/drivers/emulators/polytec_emulator.h"

#include <algorithm>
#include <cmath>

#include "ldv/drivers/polytec_codec.h"

namespace ldv::drivers {

Result<std::unique_ptr<PolytecEmulator>> PolytecEmulator::create(
    std::shared_ptr<Vibrometer> backing, std::unique_ptr<Transport> transport,
    std::shared_ptr<Clock> clock, PolytecEmulatorOptions options) {
  if (!backing || !transport)
    return Status(StatusCode::invalid_argument, "Polytec emulator: no backing device or transport");
  std::unique_ptr<PolytecEmulator> e(new PolytecEmulator(std::move(backing), std::move(transport),
                                                         std::move(clock), std::move(options)));
  e->start();
  return e;
}

PolytecEmulator::PolytecEmulator(std::shared_ptr<Vibrometer> backing,
                                 std::unique_ptr<Transport> transport, std::shared_ptr<Clock> clock,
                                 PolytecEmulatorOptions options)
    : Emulator("Polytec emulator", std::move(transport), std::move(clock), options.faults,
               options.link_baud),
      backing_(std::move(backing)),
      options_(std::move(options)) {}

PolytecEmulator::~PolytecEmulator() {
  stop();
}

std::optional<Bytes> PolytecEmulator::next_request(Bytes& buffer) {
  auto it = std::find(buffer.begin(), buffer.end(), static_cast<std::uint8_t>('\n'));
  if (it == buffer.end()) return std::nullopt;
  Bytes line(buffer.begin(), it);
  buffer.erase(buffer.begin(), it + 1);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

std::string PolytecEmulator::reply_for(const std::string& line, bool& is_set) {
  auto req = polytec::decode_request(line);
  is_set = false;
  if (!req) return "Error: " + req.status().message();
  const auto& r = *req;
  is_set = r.verb == "Set";
  const std::string key = r.device + "," + r.property;
  auto ack = [&]() -> std::string { return acknowledge_ ? "OK" : ""; };
  auto err = [&](const std::string& what) { return "Error: " + what; };
  auto need_value = [&](std::size_t n) { return r.values.size() == n; };
  auto status_err = [&](const Status& s) { return err(s.message()); };

  if (r.verb == "GetDevInfo") {
    if (key == "Controller,Name") return options_.controller_name;
    if (key == "SensorHead,Name") return "OFV-505";
    if (key == "SensorHead,Focus") {
      auto fr = backing_->focus_range();
      if (!fr) return status_err(fr.status());
      return std::to_string(fr->min_step) + "," + std::to_string(fr->max_step);
    }
    if (key == "SignalLevel,Value") {
      auto fs = backing_->signal_level_full_scale();
      if (!fs) return status_err(fs.status());
      return "0," + std::to_string(*fs);
    }
    if (key == "VeloDec,Range") {
      std::string out;
      for (double v : options_.velocity_ranges_mm_s_per_v)
        out += (out.empty() ? "" : ",") + polytec::format_velocity_range(v);
      return out;
    }
    if (key == "SensorHead,AutoFocusSpan") return "Full,Medium,Small";
    if (key == "SensorHead,AutoFocusResult") return "Idle,Searching,Found,NotFound";
    return err("unknown property " + key);
  }
  if (r.verb == "Get") {
    if (key == "Interface,Echo") return echo_ ? "On" : "Off";
    if (key == "Interface,Acknowledge") return acknowledge_ ? "On" : "Off";
    if (key == "Controller,Name") return options_.controller_name;
    if (key == "SensorHead,Focus") {
      auto f = backing_->focus_step();
      return f ? std::to_string(*f) : status_err(f.status());
    }
    if (key == "SensorHead,AutoFocusResult") {
      auto s = backing_->autofocus_status();
      return s ? polytec::format_autofocus_result(s->state) : status_err(s.status());
    }
    if (key == "SensorHead,AutoFocusSpan") return polytec::format_span(span_);
    if (key == "SensorHead,AutoFocusArea")
      return std::to_string(area_min_) + "," + std::to_string(area_max_);
    if (key == "SignalLevel,Value") {
      auto l = backing_->signal_level();
      return l ? std::to_string(*l) : status_err(l.status());
    }
    if (key == "SensorHead,Laser") {
      auto l = backing_->laser_on();
      return l ? (*l ? "1" : "0") : status_err(l.status());
    }
    if (key == "VeloDec,Range") {
      auto v = backing_->velocity_range();
      return v ? polytec::format_velocity_range(*v) : status_err(v.status());
    }
    return err("unknown property " + key);
  }
  // Set
  if (key == "Interface,Echo" && need_value(1)) {
    if (r.values[0] != "On" && r.values[0] != "Off") return err("Echo must be On or Off");
    echo_ = r.values[0] == "On";
    return ack();
  }
  if (key == "Interface,Acknowledge" && need_value(1)) {
    if (r.values[0] != "On" && r.values[0] != "Off") return err("Acknowledge must be On or Off");
    acknowledge_ = r.values[0] == "On";
    return ack();
  }
  if (key == "SensorHead,StatusUpdate") return ack();
  if (key == "SensorHead,Focus" && need_value(1)) {
    auto step = polytec::parse_int(r.values[0]);
    if (!step) return err("focus '" + r.values[0] + "' is not an integer");
    Status s = backing_->set_focus_step(*step);
    return s.ok() ? ack() : status_err(s);
  }
  if (key == "SensorHead,AutoFocusSpan" && need_value(1)) {
    auto sp = polytec::parse_span(r.values[0]);
    if (!sp) return err("span '" + r.values[0] + "' is not Full, Medium or Small");
    span_ = *sp;
    area_mode_ = false;
    return ack();
  }
  if (key == "SensorHead,AutoFocusArea" && need_value(2)) {
    auto lo = polytec::parse_int(r.values[0]), hi = polytec::parse_int(r.values[1]);
    if (!lo || !hi || *lo > *hi) return err("area must be min,max");
    area_min_ = *lo;
    area_max_ = *hi;
    area_mode_ = true;
    return ack();
  }
  if (key == "SensorHead,AutoFocus" && need_value(1)) {
    if (r.values[0] != "Search") return err("AutoFocus accepts Search");
    Status s = area_mode_ ? backing_->start_autofocus_area(area_min_, area_max_)
                          : backing_->start_autofocus(span_);
    return s.ok() ? ack() : status_err(s);
  }
  if (key == "SensorHead,Laser" && need_value(1)) {
    if (r.values[0] != "0" && r.values[0] != "1") return err("Laser must be 0 or 1");
    Status s = backing_->set_laser(r.values[0] == "1");
    return s.ok() ? ack() : status_err(s);
  }
  if (key == "VeloDec,Range" && need_value(1)) {
    auto v = polytec::parse_velocity_range(r.values[0]);
    if (!v) return err("range '" + r.values[0] + "' is not N mm/s/V");
    const bool offered = std::any_of(options_.velocity_ranges_mm_s_per_v.begin(),
                                     options_.velocity_ranges_mm_s_per_v.end(),
                                     [&](double x) { return std::abs(x - *v) < 1e-9; });
    if (!offered) return err("range " + r.values[0] + " not installed");
    Status s = backing_->set_velocity_range(*v);
    return s.ok() ? ack() : status_err(s);
  }
  return err("cannot set " + key);
}

std::vector<Bytes> PolytecEmulator::handle(const Bytes& request) {
  const std::string line = to_string(request);
  std::string out;
  if (echo_) out = line + "\n";  // echo of what arrived, before it is executed
  bool is_set = false;
  const std::string reply = reply_for(line, is_set);
  if (!reply.empty()) out += reply + "\n";
  if (out.empty()) return {};
  return {to_bytes(out)};
}

}  // namespace ldv::drivers
