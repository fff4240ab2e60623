#include "ldv/drivers/make_devices.h"

#include <chrono>
#include <cstdio>
#include <numbers>

#include "ldv/drivers/emulators/polytec_emulator.h"
#include "ldv/drivers/emulators/ptu_emulator.h"
#include "ldv/drivers/emulators/visca_emulator.h"
#include "ldv/drivers/frame_source.h"

namespace ldv::drivers {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

std::string fmt(double v, const char* f = "%.6g") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

Status prefixed(const Status& s, const std::string& who) {
  return Status(s.code(), who + ": " + s.message());
}

Result<std::unique_ptr<Transport>> open_real_link(const LinkConfig& l) {
  switch (l.kind) {
    case LinkKind::serial: return open_serial({l.port, l.baud});
    case LinkKind::tcp:
      return open_tcp(l.host, l.net_port, std::max(1.0, l.timing.reply_timeout_s));
    case LinkKind::udp: return open_udp(l.host, l.net_port);
    case LinkKind::pty: break;
  }
  return Status(StatusCode::invalid_argument, "a pty link needs an emulator");
}

// The server end for an emulator and a way to open the matching client end for the driver.
struct EmulatedLink {
  std::unique_ptr<Transport> server;
  std::string slave_path;
  int port = 0;
};

Result<EmulatedLink> open_emulated_server(LinkKind kind) {
  EmulatedLink e;
  switch (kind) {
    case LinkKind::serial:
    case LinkKind::pty: {
      auto pty = PtyMaster::open();
      if (!pty) return pty.status();
      e.slave_path = (*pty)->slave_path();
      e.server = std::move(*pty);
      return e;
    }
    case LinkKind::tcp: {
      auto s = TcpServer::listen(0);
      if (!s) return s.status();
      e.port = (*s)->port();
      e.server = std::move(*s);
      return e;
    }
    case LinkKind::udp: {
      auto s = UdpServer::bind(0);
      if (!s) return s.status();
      e.port = (*s)->port();
      e.server = std::move(*s);
      return e;
    }
  }
  return Status(StatusCode::invalid_argument, "unknown link");
}

Result<std::unique_ptr<Transport>> open_emulated_client(LinkKind kind, const EmulatedLink& e,
                                                        int baud) {
  switch (kind) {
    case LinkKind::serial:
    case LinkKind::pty: return open_serial({e.slave_path, baud});
    case LinkKind::tcp: return open_tcp("127.0.0.1", e.port, 2.0);
    case LinkKind::udp: return open_udp("127.0.0.1", e.port);
  }
  return Status(StatusCode::invalid_argument, "unknown link");
}

Status build_ptu(const DeviceConfig& c, DeviceRig& rig) {
  const auto& pc = c.ptu;
  if (pc.mode == DeviceMode::sim) {
    if (!rig.sim.ptu) return {StatusCode::not_supported, "ptu: the simulator has no PTU"};
    rig.devices.ptu = rig.sim.ptu;
    return {};
  }
  std::unique_ptr<Transport> client;
  if (pc.mode == DeviceMode::emulated) {
    if (!rig.sim.ptu)
      return {StatusCode::not_supported, "ptu: the simulator has no PTU to emulate"};
    auto link = open_emulated_server(pc.link.kind);
    if (!link) return prefixed(link.status(), "ptu");
    PtuEmulatorOptions eo;
    eo.faults = c.faults;
    eo.link_baud = 0;  // the simulated devices already spend a serial round trip per call
    auto emu = PtuEmulator::create(rig.sim.ptu, std::move(link->server), rig.devices.clock, eo);
    if (!emu) return prefixed(emu.status(), "ptu");
    rig.emulators.push_back(std::shared_ptr<Emulator>(std::move(*emu)));
    auto cl = open_emulated_client(pc.link.kind, *link, pc.link.baud);
    if (!cl) return prefixed(cl.status(), "ptu");
    client = std::move(*cl);
  } else {
    auto cl = open_real_link(pc.link);
    if (!cl) return prefixed(cl.status(), "ptu");
    client = std::move(*cl);
  }
  PtuDriverOptions o;
  o.link = pc.link.timing;
  auto d = PtuDriver::connect(std::move(client), rig.devices.clock, o);
  if (!d) return d.status();
  rig.ptu_driver = std::shared_ptr<PtuDriver>(std::move(*d));
  rig.devices.ptu = rig.ptu_driver;
  return {};
}

Status build_camera(const DeviceConfig& c, DeviceRig& rig) {
  const auto& cc = c.camera;
  if (cc.mode == DeviceMode::sim) {
    if (!rig.sim.camera) return {StatusCode::not_supported, "camera: the simulator has no camera"};
    rig.devices.camera = rig.sim.camera;
    return {};
  }
  ViscaOptions o;
  o.over_ip = cc.link.kind == LinkKind::udp;
  o.address = cc.address;
  o.link = cc.link.timing;
  o.model = cc.model;
  o.completion_timeout_s = cc.completion_timeout_s;
  std::unique_ptr<Transport> client;
  std::unique_ptr<FrameSource> video;
  if (cc.mode == DeviceMode::emulated) {
    if (!rig.sim.camera)
      return {StatusCode::not_supported, "camera: the simulator has no camera to emulate"};
    auto limits = rig.sim.camera->limits();
    if (!limits) return prefixed(limits.status(), "camera");
    ViscaEmulatorOptions eo;
    eo.faults = c.faults;
    eo.over_ip = o.over_ip;
    eo.link_baud = 0;  // as above
    eo.model = ViscaEmulator::model_for(*limits, cc.model.pan_deg_per_count);
    o.model = eo.model;
    auto link = open_emulated_server(cc.link.kind);
    if (!link) return prefixed(link.status(), "camera");
    auto emu =
        ViscaEmulator::create(rig.sim.camera, std::move(link->server), rig.devices.clock, eo);
    if (!emu) return prefixed(emu.status(), "camera");
    std::shared_ptr<ViscaEmulator> shared(std::move(*emu));
    rig.emulators.push_back(shared);
    std::weak_ptr<ViscaEmulator> weak = shared;
    video = std::make_unique<CallbackFrameSource>(
        "simulated video through the VISCA emulator",
        [weak](double timeout_s) -> Result<CameraFrame> {
          auto e = weak.lock();
          if (!e) return Status(StatusCode::disconnected, "camera: emulator stopped");
          return e->grab(timeout_s);
        },
        limits->width_px, limits->height_px, limits->frame_period_s);
    auto cl = open_emulated_client(cc.link.kind, *link, cc.link.baud);
    if (!cl) return prefixed(cl.status(), "camera");
    client = std::move(*cl);
  } else {
    auto cl = open_real_link(cc.link);
    if (!cl) return prefixed(cl.status(), "camera");
    client = std::move(*cl);
    auto v = open_video(cc.video, rig.devices.clock);
    if (!v) return prefixed(v.status(), "camera");
    video = std::move(*v);
  }
  auto d = ViscaCamera::connect(std::move(client), std::move(video), rig.devices.clock, o);
  if (!d) return d.status();
  rig.camera_driver = std::shared_ptr<ViscaCamera>(std::move(*d));
  rig.devices.camera = rig.camera_driver;
  return {};
}

Status build_ldv(const DeviceConfig& c, DeviceRig& rig) {
  const auto& lc = c.ldv;
  if (lc.mode == DeviceMode::sim) {
    if (!rig.sim.ldv) return {StatusCode::not_supported, "ldv: the simulator has no vibrometer"};
    rig.devices.ldv = rig.sim.ldv;
    return {};
  }
  std::unique_ptr<Transport> client;
  if (lc.mode == DeviceMode::emulated) {
    if (!rig.sim.ldv)
      return {StatusCode::not_supported, "ldv: the simulator has no vibrometer to emulate"};
    auto link = open_emulated_server(lc.link.kind);
    if (!link) return prefixed(link.status(), "ldv");
    PolytecEmulatorOptions eo;
    eo.faults = c.faults;
    eo.link_baud = 0;  // as above
    auto emu = PolytecEmulator::create(rig.sim.ldv, std::move(link->server), rig.devices.clock, eo);
    if (!emu) return prefixed(emu.status(), "ldv");
    rig.emulators.push_back(std::shared_ptr<Emulator>(std::move(*emu)));
    auto cl = open_emulated_client(lc.link.kind, *link, lc.link.baud);
    if (!cl) return prefixed(cl.status(), "ldv");
    client = std::move(*cl);
  } else {
    auto cl = open_real_link(lc.link);
    if (!cl) return prefixed(cl.status(), "ldv");
    client = std::move(*cl);
  }
  PolytecOptions o;
  o.link = lc.link.timing;
  o.velocity_decoder = lc.velocity_decoder;
  auto d = PolytecVibrometer::connect(std::move(client), rig.devices.clock, o);
  if (!d) return d.status();
  rig.ldv_driver = std::shared_ptr<PolytecVibrometer>(std::move(*d));
  rig.devices.ldv = rig.ldv_driver;
  return {};
}

Status build_velocity(const DeviceConfig& c, const FactoryHooks& hooks, DeviceRig& rig) {
  if (c.velocity.mode == DeviceMode::real) {
    if (!hooks.make_real_velocity)
      return {StatusCode::not_supported,
              "velocity: a real velocity input needs the audio layer's hook "
              "(FactoryHooks::make_real_velocity)"};
    auto v = hooks.make_real_velocity(c.velocity, rig.devices.clock);
    if (!v) return prefixed(v.status(), "velocity");
    rig.devices.velocity = *v;
    return {};
  }
  if (!rig.sim.velocity)
    return {StatusCode::not_supported, "velocity: the simulator has no velocity output"};
  rig.devices.velocity = rig.sim.velocity;
  return {};
}

Status build_sim(const DeviceConfig& c, const FactoryHooks& hooks, DeviceRig& rig) {
  rig.devices.clock = make_clock(c.fast_clock);
  if (!c.needs_simulator()) return {};
  SimHook sim = hooks.make_sim ? hooks.make_sim : default_sim_hook();
  if (!sim)
    return {StatusCode::not_supported,
            c.source + ": sim and emulated devices need the simulator, and this build has none"};
  auto s = sim(c, rig.devices.clock);
  if (!s) return s.status();
  rig.sim = *s;
  if (rig.sim.clock) rig.devices.clock = rig.sim.clock;
  return {};
}

}  // namespace

DeviceRig::~DeviceRig() {
  devices = {};
  ptu_driver.reset();
  camera_driver.reset();
  ldv_driver.reset();
  for (auto& e : emulators)
    if (e) e->stop();
  emulators.clear();
  sim = {};
}

LinkStats DeviceRig::total_link_stats() const {
  LinkStats t;
  auto add = [&](const LinkStats& s) {
    t.requests += s.requests;
    t.timeouts += s.timeouts;
    t.protocol_errors += s.protocol_errors;
    t.device_errors += s.device_errors;
    t.resyncs += s.resyncs;
    t.reconnects += s.reconnects;
    t.retries += s.retries;
    t.recovered += s.recovered;
    t.failed += s.failed;
    t.limit_events += s.limit_events;
  };
  if (ptu_driver) add(ptu_driver->stats());
  if (camera_driver) add(camera_driver->stats());
  if (ldv_driver) add(ldv_driver->stats());
  return t;
}

std::uint64_t DeviceRig::faults_injected() const {
  std::uint64_t n = 0;
  for (const auto& e : emulators) n += e->faults().injected();
  return n;
}

Result<std::shared_ptr<DeviceRig>> make_device_rig(const DeviceConfig& config,
                                                   const FactoryHooks& hooks) {
  auto rig = std::make_shared<DeviceRig>();
  if (Status s = build_sim(config, hooks, *rig); !s.ok()) return s;
  if (Status s = build_ptu(config, *rig); !s.ok()) return s;
  if (Status s = build_camera(config, *rig); !s.ok()) return s;
  if (Status s = build_ldv(config, *rig); !s.ok()) return s;
  if (Status s = build_velocity(config, hooks, *rig); !s.ok()) return s;
  if (!rig->devices.complete())
    return Status(StatusCode::not_supported, config.source + ": device set incomplete");
  return rig;
}

Result<DeviceSet> make_devices(const DeviceConfig& config, const FactoryHooks& hooks) {
  auto rig = make_device_rig(config, hooks);
  if (!rig) return rig.status();
  std::shared_ptr<DeviceRig> r = *rig;
  DeviceSet out;
  out.clock = std::shared_ptr<Clock>(r, r->devices.clock.get());
  out.camera = std::shared_ptr<PtzCamera>(r, r->devices.camera.get());
  out.ptu = std::shared_ptr<PanTiltUnit>(r, r->devices.ptu.get());
  out.ldv = std::shared_ptr<Vibrometer>(r, r->devices.ldv.get());
  out.velocity = std::shared_ptr<VelocitySource>(r, r->devices.velocity.get());
  return out;
}

std::vector<ProbeReport> probe_devices(const DeviceConfig& config, const FactoryHooks& hooks) {
  std::vector<ProbeReport> out;
  DeviceRig base;
  Status sim_status = build_sim(config, hooks, base);
  auto probe = [&](const std::string& device, DeviceMode mode, auto build, auto describe) {
    ProbeReport r;
    r.device = device;
    r.mode = to_string(mode);
    if (!sim_status.ok() && mode != DeviceMode::real) {
      r.status = sim_status.to_string();
      out.push_back(r);
      return;
    }
    DeviceRig rig;
    rig.devices.clock = base.devices.clock;
    rig.sim = base.sim;
    const auto t0 = std::chrono::steady_clock::now();
    Status s = build(rig);
    r.connect_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.ok = s.ok();
    r.status = s.to_string();
    if (s.ok()) describe(rig, r);
    rig.sim = {};
    out.push_back(std::move(r));
  };
  probe(
      "ptu", config.ptu.mode, [&](DeviceRig& g) { return build_ptu(config, g); },
      [](DeviceRig& g, ProbeReport& r) {
        if (!g.ptu_driver) {
          r.endpoint = "simulator";
          r.facts.emplace_back("name", g.devices.ptu->name());
          return;
        }
        const auto info = g.ptu_driver->info();
        r.endpoint = g.ptu_driver->transport_description();
        r.facts.emplace_back("version", info.version);
        r.facts.emplace_back("resolution_arcsec", fmt(info.pan_resolution_arcsec) + " / " +
                                                      fmt(info.tilt_resolution_arcsec));
        r.facts.emplace_back("pan_limits_counts",
                             std::to_string(info.pan_min) + " .. " + std::to_string(info.pan_max));
        r.facts.emplace_back("tilt_limits_counts", std::to_string(info.tilt_min) + " .. " +
                                                       std::to_string(info.tilt_max));
        r.facts.emplace_back("upper_speed_counts_s", std::to_string(info.pan_upper_speed) + " / " +
                                                         std::to_string(info.tilt_upper_speed));
        if (auto p = g.ptu_driver->position())
          r.facts.emplace_back(
              "position_deg", fmt(p->pan_rad * kDegPerRad) + " / " + fmt(p->tilt_rad * kDegPerRad));
        r.link = g.ptu_driver->stats();
      });
  probe(
      "camera", config.camera.mode, [&](DeviceRig& g) { return build_camera(config, g); },
      [](DeviceRig& g, ProbeReport& r) {
        if (!g.camera_driver) {
          r.endpoint = "simulator";
          r.facts.emplace_back("name", g.devices.camera->name());
          return;
        }
        const auto info = g.camera_driver->info();
        r.endpoint = g.camera_driver->transport_description();
        char b[96];
        std::snprintf(b, sizeof b, "vendor %04X model %04X rom %04X sockets %d", info.vendor,
                      info.model, info.rom, info.sockets);
        r.facts.emplace_back("version", b);
        if (auto l = g.camera_driver->limits()) {
          r.facts.emplace_back("pan_range_deg", fmt(l->pan_min_rad * kDegPerRad) + " .. " +
                                                    fmt(l->pan_max_rad * kDegPerRad));
          r.facts.emplace_back("tilt_range_deg", fmt(l->tilt_min_rad * kDegPerRad) + " .. " +
                                                     fmt(l->tilt_max_rad * kDegPerRad));
          r.facts.emplace_back("zoom_range",
                               std::to_string(l->zoom_min) + " .. " + std::to_string(l->zoom_max));
          r.facts.emplace_back("video", std::to_string(l->width_px) + "x" +
                                            std::to_string(l->height_px) + " @ " +
                                            fmt(1.0 / l->frame_period_s) + " Hz");
        }
        if (auto p = g.camera_driver->position())
          r.facts.emplace_back("position", fmt(p->pan_rad * kDegPerRad) + " / " +
                                               fmt(p->tilt_rad * kDegPerRad) + " deg, zoom " +
                                               std::to_string(p->zoom_position));
        auto f = g.camera_driver->grab(2.0);
        r.facts.emplace_back("frame", f ? std::to_string(f->image_bgr.cols) + "x" +
                                              std::to_string(f->image_bgr.rows) +
                                              " at t=" + fmt(f->device_time_s) + " s"
                                        : f.status().to_string());
        r.link = g.camera_driver->stats();
      });
  probe(
      "ldv", config.ldv.mode, [&](DeviceRig& g) { return build_ldv(config, g); },
      [](DeviceRig& g, ProbeReport& r) {
        if (!g.ldv_driver) {
          r.endpoint = "simulator";
          r.facts.emplace_back("name", g.devices.ldv->name());
          return;
        }
        const auto info = g.ldv_driver->info();
        r.endpoint = g.ldv_driver->transport_description();
        r.facts.emplace_back("controller", info.controller_name);
        r.facts.emplace_back("focus_range", std::to_string(info.focus.min_step) + " .. " +
                                                std::to_string(info.focus.max_step));
        r.facts.emplace_back("level_full_scale", std::to_string(info.level_full_scale));
        std::string ranges;
        for (double v : info.velocity_ranges_mm_s_per_v)
          ranges += (ranges.empty() ? "" : ", ") + fmt(v);
        r.facts.emplace_back("velocity_ranges_mm_s_per_v", ranges);
        if (auto f = g.ldv_driver->focus_step())
          r.facts.emplace_back("focus_step", std::to_string(*f));
        if (auto l = g.ldv_driver->signal_level())
          r.facts.emplace_back("signal_level", std::to_string(*l));
        r.link = g.ldv_driver->stats();
      });
  probe(
      "velocity", config.velocity.mode,
      [&](DeviceRig& g) { return build_velocity(config, hooks, g); },
      [](DeviceRig& g, ProbeReport& r) {
        r.endpoint = g.sim.velocity == g.devices.velocity ? "simulator" : "real input";
        r.facts.emplace_back("sample_rate_hz", fmt(g.devices.velocity->sample_rate_hz()));
      });
  return out;
}

}  // namespace ldv::drivers
