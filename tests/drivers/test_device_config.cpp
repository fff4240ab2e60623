#include <gtest/gtest.h>

#include "ldv/drivers/device_config.h"
#include "ldv/drivers/make_devices.h"

namespace ldv::drivers {
namespace {

TEST(DeviceConfig, ParsesTheShippedFiles) {
  for (const char* name : {"emulated.json", "sim.json", "real.example.json"}) {
    SCOPED_TRACE(name);
    auto c = load_device_config(std::string(LDV_SOURCE_DIR) + "/assets/devices/" + name);
    ASSERT_TRUE(c.ok()) << c.status().to_string();
  }
  auto e = load_device_config(std::string(LDV_SOURCE_DIR) + "/assets/devices/emulated.json");
  EXPECT_EQ(e->ptu.mode, DeviceMode::emulated);
  EXPECT_EQ(e->ptu.link.kind, LinkKind::pty);
  EXPECT_EQ(e->camera.link.kind, LinkKind::udp);
  EXPECT_EQ(e->ldv.link.baud, 115200);
  EXPECT_TRUE(e->fast_clock);
  auto r = load_device_config(std::string(LDV_SOURCE_DIR) + "/assets/devices/real.example.json");
  EXPECT_EQ(r->ptu.link.port, "/dev/ttyUSB0");
  EXPECT_EQ(r->camera.video, "/dev/video0");
  EXPECT_FALSE(r->needs_simulator());
}

TEST(DeviceConfig, NamesTheFieldOfEachError) {
  struct Case {
    const char* json;
    const char* expected;
  };
  const Case cases[] = {
      {"{", "t.json: not valid JSON"},
      {R"({"ptu": {"mode": "fake"}})", "t.json: ptu.mode: 'fake' is not sim, emulated or real"},
      {R"({"ptu": {"mode": "real", "link": "usb"}})",
       "t.json: ptu.link: 'usb' is not serial, pty, tcp or udp"},
      {R"({"ptu": {"mode": "real", "link": "serial"}})",
       "t.json: ptu.port: a real serial link needs a port"},
      {R"({"ptu": {"mode": "real", "link": "serial", "port": "/dev/x", "baud": 12345}})",
       "t.json: ptu.baud: 12345 is not a standard rate"},
      {R"({"ptu": {"mode": "real", "link": "serial", "port": "/dev/x", "bawd": 9600}})",
       "t.json: ptu.bawd: unknown field"},
      {R"({"ldv": {"mode": "real", "link": "udp", "net_port": 1}})",
       "t.json: ldv.link: 'udp' is not possible for this device"},
      {R"({"camera": {"mode": "real", "link": "udp", "net_port": 52381}})",
       "t.json: camera.video: a real camera needs"},
      {R"({"camera": {"mode": "real", "link": "udp", "net_port": 70000, "video": "0"}})",
       "t.json: camera.net_port: 70000 outside [0, 65535]"},
      {R"({"ptu": {"mode": "sim"}})", "t.json: scene: sim and emulated devices need a scene file"},
      {R"({"clock": "slow"})", "t.json: clock: 'slow' is not fast or real"},
      {R"({"velocity": {"mode": "emulated"}})",
       "t.json: velocity.mode: 'emulated' is not sim or real"},
      {R"({"faults": {"probability": 2}})", "t.json: faults.probability: 2 outside [0.0, 1.0]"},
      {R"([1, 2])", "t.json: : must be an object"},
  };
  for (const auto& c : cases) {
    auto r = parse_device_config(c.json, "t.json");
    ASSERT_FALSE(r.ok()) << c.json;
    EXPECT_EQ(r.status().code(), StatusCode::invalid_argument);
    EXPECT_EQ(r.status().message().rfind(c.expected, 0), 0u) << "got: " << r.status().message();
  }
}

TEST(DeviceFactory, RealDevicesThatAreAbsentFailClearly) {
  auto c = parse_device_config(
      R"({"ptu": {"mode": "real", "link": "serial", "port": "/dev/ldv-no-such-port"},
          "camera": {"mode": "real", "link": "udp", "net_port": 9, "video": "0"},
          "ldv": {"mode": "real", "link": "serial", "port": "/dev/ldv-no-such-port"},
          "velocity": {"mode": "real"}})",
      "absent.json");
  ASSERT_TRUE(c.ok()) << c.status().to_string();
  auto d = make_devices(*c);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::disconnected) << d.status().to_string();
  EXPECT_NE(d.status().message().find("/dev/ldv-no-such-port"), std::string::npos)
      << d.status().message();
  const auto probe = probe_devices(*c);
  ASSERT_EQ(probe.size(), 4u);
  for (const auto& p : probe) EXPECT_FALSE(p.ok) << p.device;
}

}  // namespace
}  // namespace ldv::drivers
