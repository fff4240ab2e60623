#include "ldv/drivers/device_config.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace ldv::drivers {

const char* to_string(DeviceMode mode) {
  switch (mode) {
    case DeviceMode::sim: return "sim";
    case DeviceMode::emulated: return "emulated";
    case DeviceMode::real: return "real";
  }
  return "?";
}

const char* to_string(LinkKind kind) {
  switch (kind) {
    case LinkKind::serial: return "serial";
    case LinkKind::pty: return "pty";
    case LinkKind::tcp: return "tcp";
    case LinkKind::udp: return "udp";
  }
  return "?";
}

bool DeviceConfig::needs_simulator() const {
  return ptu.mode != DeviceMode::real || camera.mode != DeviceMode::real ||
         ldv.mode != DeviceMode::real || velocity.mode != DeviceMode::real;
}

namespace {

using nlohmann::json;

struct ConfigError {
  std::string message;
};

class Reader {
 public:
  Reader(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object()) fail("must be an object");
  }
  [[noreturn]] void fail(const std::string& what) const { throw ConfigError{path_ + ": " + what}; }
  std::string at(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool has(const std::string& key) {
    seen_.insert(key);
    return j_.contains(key);
  }
  const json& raw(const std::string& key) {
    seen_.insert(key);
    return j_.at(key);
  }
  std::string str(const std::string& key, std::string fallback) {
    if (!has(key)) return fallback;
    const auto& v = j_.at(key);
    if (!v.is_string()) throw ConfigError{at(key) + ": must be a string"};
    return v.get<std::string>();
  }
  double num(const std::string& key, double fallback, double lo, double hi) {
    if (!has(key)) return fallback;
    const auto& v = j_.at(key);
    if (!v.is_number()) throw ConfigError{at(key) + ": must be a number"};
    const double d = v.get<double>();
    if (!(d >= lo && d <= hi))
      throw ConfigError{at(key) + ": " + v.dump() + " outside [" + json(lo).dump() + ", " +
                        json(hi).dump() + "]"};
    return d;
  }
  int integer(const std::string& key, int fallback, int lo, int hi) {
    if (!has(key)) return fallback;
    const auto& v = j_.at(key);
    if (!v.is_number_integer()) throw ConfigError{at(key) + ": must be an integer"};
    const auto d = v.get<long long>();
    if (d < lo || d > hi)
      throw ConfigError{at(key) + ": " + v.dump() + " outside [" + std::to_string(lo) + ", " +
                        std::to_string(hi) + "]"};
    return static_cast<int>(d);
  }
  // Unknown keys are errors: a misspelt "baud" must not silently fall back to a default.
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!seen_.count(it.key())) throw ConfigError{at(it.key()) + ": unknown field"};
  }
  const std::string& path() const { return path_; }

 private:
  const json& j_;
  std::string path_;
  std::set<std::string> seen_;
};

DeviceMode parse_mode(Reader& r, bool allow_emulated = true) {
  const std::string m = r.str("mode", "sim");
  if (m == "sim") return DeviceMode::sim;
  if (m == "emulated" && allow_emulated) return DeviceMode::emulated;
  if (m == "real") return DeviceMode::real;
  throw ConfigError{r.at("mode") + ": '" + m + "' is not " +
                    (allow_emulated ? "sim, emulated or real" : "sim or real")};
}

LinkConfig parse_link(Reader& r, DeviceMode mode, LinkKind default_kind, int default_baud,
                      const std::set<LinkKind>& allowed) {
  LinkConfig l;
  const std::string k = r.str("link", to_string(default_kind));
  if (k == "serial")
    l.kind = LinkKind::serial;
  else if (k == "pty")
    l.kind = LinkKind::pty;
  else if (k == "tcp")
    l.kind = LinkKind::tcp;
  else if (k == "udp")
    l.kind = LinkKind::udp;
  else
    throw ConfigError{r.at("link") + ": '" + k + "' is not serial, pty, tcp or udp"};
  if (!allowed.count(l.kind))
    throw ConfigError{r.at("link") + ": '" + k + "' is not possible for this device"};
  if (mode == DeviceMode::emulated && l.kind == LinkKind::serial) l.kind = LinkKind::pty;
  if (mode == DeviceMode::real && l.kind == LinkKind::pty)
    throw ConfigError{r.at("link") + ": pty links exist only for emulated devices"};
  l.port = r.str("port", "");
  static const std::set<int> bauds{1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400};
  l.baud = r.integer("baud", default_baud, 0, 230400);
  if (!bauds.count(l.baud))
    throw ConfigError{r.at("baud") + ": " + std::to_string(l.baud) + " is not a standard rate"};
  l.host = r.str("host", "127.0.0.1");
  l.net_port = r.integer("net_port", 0, 0, 65535);
  l.timing.reply_timeout_s = r.num("reply_timeout_s", l.timing.reply_timeout_s, 0.001, 60.0);
  l.timing.retries = r.integer("retries", l.timing.retries, 0, 10);
  l.timing.drain_quiet_s = r.num("drain_quiet_s", l.timing.drain_quiet_s, 0.0, 10.0);
  l.timing.drain_max_s = r.num("drain_max_s", l.timing.drain_max_s, 0.0, 60.0);
  if (mode == DeviceMode::real) {
    if (l.kind == LinkKind::serial && l.port.empty())
      throw ConfigError{r.at("port") + ": a real serial link needs a port"};
    if ((l.kind == LinkKind::tcp || l.kind == LinkKind::udp) && l.net_port == 0)
      throw ConfigError{r.at("net_port") + ": a real network link needs a port"};
  }
  return l;
}

DeviceConfig parse(const json& root, const std::string& source) {
  DeviceConfig c;
  c.source = source;
  Reader r(root, "");
  const std::string clock = r.str("clock", "fast");
  if (clock != "fast" && clock != "real")
    throw ConfigError{"clock: '" + clock + "' is not fast or real"};
  c.fast_clock = clock == "fast";
  c.scene = r.str("scene", "");
  c.seed = static_cast<std::uint64_t>(r.num("seed", 1, 0, 9.0e15));
  if (r.has("faults")) {
    Reader f(r.raw("faults"), "faults");
    c.faults.probability = f.num("probability", 0.0, 0.0, 1.0);
    c.faults.seed = static_cast<std::uint64_t>(f.num("seed", 1, 0, 9.0e15));
    c.faults.delay_s = f.num("delay_s", c.faults.delay_s, 0.0, 60.0);
    c.faults.silence_s = f.num("silence_s", c.faults.silence_s, 0.0, 60.0);
    f.finish();
  }
  if (r.has("ptu")) {
    Reader p(r.raw("ptu"), "ptu");
    c.ptu.mode = parse_mode(p);
    c.ptu.link = parse_link(p, c.ptu.mode, LinkKind::serial, 9600,
                            {LinkKind::serial, LinkKind::pty, LinkKind::tcp});
    p.finish();
  }
  if (r.has("camera")) {
    Reader p(r.raw("camera"), "camera");
    c.camera.mode = parse_mode(p);
    c.camera.link = parse_link(p, c.camera.mode, LinkKind::serial, 9600,
                               {LinkKind::serial, LinkKind::pty, LinkKind::udp});
    c.camera.address = p.integer("address", 1, 1, 7);
    c.camera.video = p.str("video", "");
    c.camera.completion_timeout_s = p.num("completion_timeout_s", 10.0, 0.01, 600.0);
    if (p.has("model")) {
      Reader m(p.raw("model"), "camera.model");
      auto& v = c.camera.model;
      v.pan_deg_per_count = m.num("pan_deg_per_count", v.pan_deg_per_count, 1e-4, 10.0);
      v.tilt_deg_per_count = m.num("tilt_deg_per_count", v.tilt_deg_per_count, 1e-4, 10.0);
      v.pan_min_counts = m.integer("pan_min_counts", v.pan_min_counts, -32768, 32767);
      v.pan_max_counts = m.integer("pan_max_counts", v.pan_max_counts, -32768, 32767);
      v.tilt_min_counts = m.integer("tilt_min_counts", v.tilt_min_counts, -32768, 32767);
      v.tilt_max_counts = m.integer("tilt_max_counts", v.tilt_max_counts, -32768, 32767);
      v.zoom_min = m.integer("zoom_min", v.zoom_min, 0, 0xFFFF);
      v.zoom_max = m.integer("zoom_max", v.zoom_max, 0, 0xFFFF);
      v.pan_speed = m.integer("pan_speed", v.pan_speed, 1, 0x18);
      v.tilt_speed = m.integer("tilt_speed", v.tilt_speed, 1, 0x17);
      if (v.pan_min_counts > v.pan_max_counts || v.tilt_min_counts > v.tilt_max_counts ||
          v.zoom_min > v.zoom_max)
        throw ConfigError{"camera.model: a minimum is above its maximum"};
      m.finish();
    }
    if (c.camera.mode == DeviceMode::real && c.camera.video.empty())
      throw ConfigError{
          "camera.video: a real camera needs a video source (V4L2 index or path, RTSP URL, file)"};
    p.finish();
  }
  if (r.has("ldv")) {
    Reader p(r.raw("ldv"), "ldv");
    c.ldv.mode = parse_mode(p);
    c.ldv.link =
        parse_link(p, c.ldv.mode, LinkKind::serial, 115200, {LinkKind::serial, LinkKind::pty});
    c.ldv.velocity_decoder = p.integer("velocity_decoder", 0, 0, 9);
    p.finish();
  }
  if (r.has("velocity")) {
    Reader p(r.raw("velocity"), "velocity");
    c.velocity.mode = parse_mode(p, false);
    c.velocity.device = p.str("device", "default");
    c.velocity.sample_rate_hz = p.num("sample_rate_hz", 48000.0, 1000.0, 1.0e6);
    c.velocity.channel = p.integer("channel", 0, 0, 63);
    p.finish();
  }
  r.finish();
  if (c.needs_simulator() && c.scene.empty())
    throw ConfigError{"scene: sim and emulated devices need a scene file for the simulator"};
  return c;
}

}  // namespace

Result<DeviceConfig> parse_device_config(const std::string& json_text, const std::string& source) {
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::exception& e) {  // bad syntax, or a number out of range such as 1e999
    return Status(StatusCode::invalid_argument, source + ": not valid JSON: " + e.what());
  }
  try {
    return parse(root, source);
  } catch (const ConfigError& e) {
    return Status(StatusCode::invalid_argument, source + ": " + e.message);
  } catch (const json::exception& e) {
    return Status(StatusCode::invalid_argument, source + ": " + e.what());
  }
}

Result<DeviceConfig> load_device_config(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return Status(StatusCode::io_error, file.string() + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  auto c = parse_device_config(ss.str(), file.string());
  if (!c) return c;
  // A relative scene path that does not exist from the current folder is looked up from the
  // file's folder and then its parents (assets/devices/emulated.json names
  // assets/scenes/corridor.json, relative to the repository root).
  namespace fs = std::filesystem;
  const fs::path scene(c->scene);
  if (!c->scene.empty() && scene.is_relative() && !fs::exists(scene)) {
    std::error_code ec;
    for (fs::path dir = fs::absolute(file, ec).parent_path(); !ec && !dir.empty();
         dir = dir.parent_path()) {
      if (fs::exists(dir / scene)) {
        c->scene = (dir / scene).lexically_normal().string();
        break;
      }
      if (dir == dir.root_path()) break;
    }
  }
  return c;
}

}  // namespace ldv::drivers
