#include <gtest/gtest.h>

#include "fake_devices.h"
#include "ldv/drivers/emulators/visca_emulator.h"
#include "ldv/drivers/visca_camera.h"
#include "link_options.h"

namespace ldv::drivers {
namespace {

using testing::deg;

enum class Link { serial_pty, ip_udp };

struct CamRig {
  std::shared_ptr<FastClock> clock = std::make_shared<FastClock>();
  std::shared_ptr<testing::FakeCamera> backing = std::make_shared<testing::FakeCamera>(clock);
  std::unique_ptr<ViscaEmulator> emulator;
  std::unique_ptr<ViscaCamera> driver;
};

CamRig make_rig(Link link, ViscaModel driver_model = {}) {
  CamRig rig;
  ViscaEmulatorOptions eo;
  eo.faults = testing::fast_faults();
  eo.over_ip = link == Link::ip_udp;
  eo.link_baud = eo.over_ip ? 0 : 9600;
  std::unique_ptr<Transport> client;
  if (link == Link::serial_pty) {
    auto pty = PtyMaster::open();
    EXPECT_TRUE(pty.ok()) << pty.status().to_string();
    const std::string path = (*pty)->slave_path();
    auto e = ViscaEmulator::create(rig.backing, std::move(*pty), rig.clock, eo);
    EXPECT_TRUE(e.ok());
    rig.emulator = std::move(*e);
    auto port = open_serial({path, 9600});
    EXPECT_TRUE(port.ok()) << port.status().to_string();
    client = std::move(*port);
  } else {
    auto server = UdpServer::bind(0);
    EXPECT_TRUE(server.ok()) << server.status().to_string();
    const int port = (*server)->port();
    auto e = ViscaEmulator::create(rig.backing, std::move(*server), rig.clock, eo);
    EXPECT_TRUE(e.ok());
    rig.emulator = std::move(*e);
    auto c = open_udp("127.0.0.1", port);
    EXPECT_TRUE(c.ok()) << c.status().to_string();
    client = std::move(*c);
  }
  ViscaOptions o;
  o.over_ip = link == Link::ip_udp;
  o.link = testing::fast_link();
  o.completion_timeout_s = 0.3;  // shorter than the delay fault, so a delay is a fault
  o.model = driver_model;
  auto* emu = rig.emulator.get();
  auto video = std::make_unique<CallbackFrameSource>(
      "emulated video", [emu](double t) { return emu->grab(t); }, 64, 48, 1.0 / 30.0);
  auto d = ViscaCamera::connect(std::move(client), std::move(video), rig.clock, o);
  EXPECT_TRUE(d.ok()) << d.status().to_string();
  if (d) rig.driver = std::move(*d);
  return rig;
}

class ViscaDriverTest : public ::testing::TestWithParam<Link> {};

TEST_P(ViscaDriverTest, IdentifiesTheCameraAndMovesPanTiltZoom) {
  auto rig = make_rig(GetParam());
  ASSERT_TRUE(rig.driver);
  EXPECT_EQ(rig.driver->info().vendor, 0x0020);
  ASSERT_TRUE(rig.driver->move_to(deg(30), deg(-10)).ok());
  ASSERT_TRUE(rig.driver->set_zoom(8000).ok());
  auto p = rig.driver->position();
  ASSERT_TRUE(p.ok()) << p.status().to_string();
  EXPECT_NEAR(p->pan_rad, deg(30), deg(0.075) / 2);
  EXPECT_NEAR(p->tilt_rad, deg(-10), deg(0.075) / 2);
  EXPECT_EQ(p->zoom_position, 8000);
  // The backing camera was commanded to the quantised angle, which the driver reads back exactly.
  auto b = rig.backing->position();
  EXPECT_DOUBLE_EQ(b->pan_rad, p->pan_rad);
  auto f = rig.driver->grab(1.0);
  ASSERT_TRUE(f.ok()) << f.status().to_string();
  EXPECT_EQ(f->image_bgr.cols, 64);
  EXPECT_GT(f->device_time_s, 0.0);
  auto l = rig.driver->limits();
  ASSERT_TRUE(l.ok());
  EXPECT_NEAR(l->pan_max_rad, deg(170), deg(0.075));
  EXPECT_EQ(l->width_px, 64);
}

TEST_P(ViscaDriverTest, RefusesOutOfRangeBeforeSendingAndMapsCameraErrors) {
  // The driver believes a wider range than the emulated camera accepts: the camera answers 41.
  ViscaModel wide;
  wide.pan_max_counts = 4000;
  auto rig = make_rig(GetParam(), wide);
  ASSERT_TRUE(rig.driver);
  const auto before = rig.emulator->stats().requests;
  EXPECT_EQ(rig.driver->move_to(deg(400), 0).code(), StatusCode::out_of_range);
  EXPECT_EQ(rig.driver->set_zoom(0x5000).code(), StatusCode::out_of_range);
  EXPECT_EQ(rig.emulator->stats().requests, before);
  Status s = rig.driver->move_to(deg(200), 0);
  EXPECT_EQ(s.code(), StatusCode::device_error) << s.to_string();
  EXPECT_NE(s.message().find("VISCA error 41 (command not executable)"), std::string::npos)
      << s.message();
}

TEST_P(ViscaDriverTest, RecoversFromEveryInjectedFault) {
  auto rig = make_rig(GetParam());
  ASSERT_TRUE(rig.driver);
  double pan = 0;
  for (FaultKind kind : kAllFaults) {
    SCOPED_TRACE(to_string(kind));
    const auto before = rig.driver->stats();
    rig.emulator->faults().inject_next(kind);
    pan += deg(5);
    Status s = rig.driver->move_to(pan, 0);
    ASSERT_TRUE(s.ok()) << s.to_string();
    auto p = rig.driver->position();
    ASSERT_TRUE(p.ok()) << p.status().to_string();
    EXPECT_NEAR(p->pan_rad, pan, deg(0.075));
    const auto after = rig.driver->stats();
    EXPECT_EQ(after.recovered, before.recovered + 1) << to_string(after);
    EXPECT_EQ(after.failed, 0u) << to_string(after);
  }
  EXPECT_EQ(rig.emulator->faults().injected(), kAllFaults.size());
}

TEST_P(ViscaDriverTest, StartZoomReturnsAtTheAckAndAwaitZoomAtTheCompletion) {
  auto rig = make_rig(GetParam());
  ASSERT_TRUE(rig.driver);
  rig.backing->set_zoom_travel_s(1.0);  // the full range in 1 s: 8192 counts in 0.5 s
  const double t0 = rig.clock->now_s();
  ASSERT_TRUE(rig.driver->start_zoom(8192).ok());
  EXPECT_LT(rig.clock->now_s() - t0, 0.25);  // back at the ACK, the lens on its way
  // Other commands go on meanwhile: a pan/tilt completes on a socket of its own.
  ASSERT_TRUE(rig.driver->move_to(deg(10), 0).ok());
  rig.clock->sleep_for(0.2);
  auto mid = rig.driver->position();
  ASSERT_TRUE(mid.ok()) << mid.status().to_string();
  EXPECT_GT(mid->zoom_position, 0);
  EXPECT_LT(mid->zoom_position, 8192);
  // A wait shorter than the travel says so; a longer one returns once the lens has arrived.
  const Status early = rig.driver->await_zoom(0.05);
  EXPECT_EQ(early.code(), StatusCode::timeout) << early.to_string();
  EXPECT_NE(early.message().find("still travelling to 8192"), std::string::npos) << early.message();
  ASSERT_TRUE(rig.driver->await_zoom(5.0).ok());
  EXPECT_GE(rig.clock->now_s() - t0, 0.5);
  EXPECT_LT(rig.clock->now_s() - t0, 0.5 + 0.1);  // within a poll or two of the arrival
  auto p = rig.driver->position();
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->zoom_position, 8192);
  // The completion came and was taken as the zoom's, not as a stray packet.
  EXPECT_EQ(rig.driver->stats().resyncs, 0u) << to_string(rig.driver->stats());
  EXPECT_EQ(rig.driver->stats().failed, 0u);
  // A zoom started while one travels waits for it first (both within the rig's 0.3 s
  // completion timeout); set_zoom waits for its own end.
  ASSERT_TRUE(rig.driver->start_zoom(6000).ok());
  const Status s = rig.driver->set_zoom(4096);
  ASSERT_TRUE(s.ok()) << s.to_string();
  p = rig.driver->position();
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->zoom_position, 4096);
  EXPECT_EQ(rig.driver->stats().resyncs, 0u) << to_string(rig.driver->stats());
}

INSTANTIATE_TEST_SUITE_P(Links, ViscaDriverTest, ::testing::Values(Link::serial_pty, Link::ip_udp),
                         [](const auto& p) {
                           return p.param == Link::serial_pty ? "serial_pty" : "ip_udp";
                         });

TEST(ViscaEmulator, AnswersMalformedPacketsWithSyntaxError) {
  auto [drv_end, dev_end] = make_pipe_pair("visca pipe");
  auto clock = std::make_shared<FastClock>();
  auto emu = ViscaEmulator::create(std::make_shared<testing::FakeCamera>(clock), std::move(dev_end),
                                   clock, {});
  ASSERT_TRUE(emu.ok());
  ASSERT_TRUE(drv_end->write(Bytes{0x81, 0x01, 0x06, 0x02, 0x18, 0xFF}).ok());
  FrameReader reader(0xFF);
  auto r = reader.next(*drv_end, 1.0);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(hex(*r), "90 60 02 FF");
}

}  // namespace
}  // namespace ldv::drivers
