#include <gtest/gtest.h>

#include "fake_devices.h"
#include "ldv/drivers/emulators/ptu_emulator.h"
#include "ldv/drivers/ptu_driver.h"
#include "link_options.h"

namespace ldv::drivers {
namespace {

using testing::deg;

struct PtuRig {
  std::shared_ptr<FastClock> clock = std::make_shared<FastClock>();
  std::shared_ptr<testing::FakePtu> backing = std::make_shared<testing::FakePtu>(clock);
  std::unique_ptr<PtuEmulator> emulator;
  std::unique_ptr<PtuDriver> driver;
};

enum class Link { pty, tcp };

PtuRig make_rig(Link link) {
  PtuRig rig;
  PtuEmulatorOptions eo;
  eo.faults = testing::fast_faults();
  std::unique_ptr<Transport> client;
  if (link == Link::pty) {
    auto pty = PtyMaster::open();
    EXPECT_TRUE(pty.ok()) << pty.status().to_string();
    const std::string path = (*pty)->slave_path();
    auto e = PtuEmulator::create(rig.backing, std::move(*pty), rig.clock, eo);
    EXPECT_TRUE(e.ok()) << e.status().to_string();
    rig.emulator = std::move(*e);
    auto port = open_serial({path, 9600});
    EXPECT_TRUE(port.ok()) << port.status().to_string();
    client = std::move(*port);
  } else {
    eo.link_baud = 0;
    auto server = TcpServer::listen(0);
    EXPECT_TRUE(server.ok()) << server.status().to_string();
    const int port = (*server)->port();
    auto e = PtuEmulator::create(rig.backing, std::move(*server), rig.clock, eo);
    EXPECT_TRUE(e.ok()) << e.status().to_string();
    rig.emulator = std::move(*e);
    auto c = open_tcp("127.0.0.1", port, 1.0);
    EXPECT_TRUE(c.ok()) << c.status().to_string();
    client = std::move(*c);
  }
  PtuDriverOptions o;
  o.link = testing::fast_link();
  auto d = PtuDriver::connect(std::move(client), rig.clock, o);
  EXPECT_TRUE(d.ok()) << d.status().to_string();
  if (d) rig.driver = std::move(*d);
  return rig;
}

class PtuDriverTest : public ::testing::TestWithParam<Link> {};

TEST_P(PtuDriverTest, ReadsLimitsAndResolutionFromTheUnit) {
  auto rig = make_rig(GetParam());
  ASSERT_TRUE(rig.driver);
  const auto info = rig.driver->info();
  EXPECT_DOUBLE_EQ(info.pan_resolution_arcsec, 46.8);  // 0.013 deg
  EXPECT_EQ(info.pan_min, -static_cast<long>(std::floor(2.7 / deg(0.013))));
  EXPECT_EQ(info.pan_max, static_cast<long>(std::floor(2.7 / deg(0.013))));
  EXPECT_EQ(info.tilt_max, static_cast<long>(std::floor(0.5 / deg(0.013))));
  EXPECT_NE(info.version.find("emulated"), std::string::npos) << info.version;
  auto l = rig.driver->limits();
  ASSERT_TRUE(l.ok());
  EXPECT_NEAR(l->pan_max_rad, 2.7, deg(0.013));
  EXPECT_NEAR(l->tilt_min_rad, -0.8, deg(0.013));
  EXPECT_NEAR(l->pan_resolution_rad, deg(0.013), 1e-12);
  EXPECT_NEAR(l->max_speed_rad_s, 1.0, deg(0.013));
}

TEST_P(PtuDriverTest, MovesAwaitsAndReadsBackQuantisedPosition) {
  auto rig = make_rig(GetParam());
  ASSERT_TRUE(rig.driver);
  const double t0 = rig.clock->now_s();
  ASSERT_TRUE(rig.driver->move_to(0.5, -0.2).ok());
  ASSERT_TRUE(rig.driver->await_motion(10.0).ok());
  EXPECT_GE(rig.clock->now_s() - t0, 0.5);  // the fake unit's slew, on device time
  auto p = rig.driver->position();
  ASSERT_TRUE(p.ok()) << p.status().to_string();
  EXPECT_NEAR(p->pan_rad, 0.5, deg(0.013) / 2 + 1e-12);
  EXPECT_NEAR(p->tilt_rad, -0.2, deg(0.013) / 2 + 1e-12);
  ASSERT_TRUE(rig.driver->move_by(0.1, 0.0).ok());
  auto q = rig.driver->position();
  ASSERT_TRUE(q.ok());
  EXPECT_NEAR(q->pan_rad, 0.6, deg(0.013));
  ASSERT_TRUE(rig.driver->set_speed(0.5, 0.5).ok());
  EXPECT_EQ(rig.driver->set_speed(100.0, 0.5).code(), StatusCode::out_of_range);
  ASSERT_TRUE(rig.driver->halt().ok());
}

TEST_P(PtuDriverTest, RefusesMovesOutsideTheLimitsBeforeSending) {
  auto rig = make_rig(GetParam());
  ASSERT_TRUE(rig.driver);
  const auto before = rig.emulator->stats().requests;
  Status s = rig.driver->move_to(3.0, 0.0);
  EXPECT_EQ(s.code(), StatusCode::out_of_range) << s.to_string();
  EXPECT_NE(s.message().find("not sent"), std::string::npos) << s.message();
  EXPECT_EQ(rig.driver->move_to(0.0, 0.6).code(), StatusCode::out_of_range);
  EXPECT_EQ(rig.driver->move_to(std::nan(""), 0.0).code(), StatusCode::invalid_argument);
  EXPECT_EQ(rig.emulator->stats().requests, before);
  EXPECT_EQ(rig.backing->moves, 0);
}

TEST_P(PtuDriverTest, ReportsTheUnitsErrorReplyWithTheCommand) {
  auto rig = make_rig(GetParam());
  ASSERT_TRUE(rig.driver);
  rig.backing->lim.pan_max_rad = 1.0;  // the mechanics now stop short of what the unit reported
  Status s = rig.driver->move_to(2.0, 0.0);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.message().rfind("PTU: reply '! fake PTU: beyond limits' to 'PP", 0), 0u)
      << s.message();
  EXPECT_EQ(rig.driver->stats().device_errors, 1u);
  EXPECT_EQ(rig.driver->stats().retries, 0u);  // an answer is not retried
}

TEST_P(PtuDriverTest, CountsAsynchronousLimitNotices) {
  auto rig = make_rig(GetParam());
  ASSERT_TRUE(rig.driver);
  rig.emulator->inject_limit_notice(true);
  rig.emulator->inject_limit_notice(false);
  auto p = rig.driver->position();
  ASSERT_TRUE(p.ok()) << p.status().to_string();
  EXPECT_EQ(rig.driver->stats().limit_events, 2u);
}

TEST_P(PtuDriverTest, RecoversFromEveryInjectedFault) {
  auto rig = make_rig(GetParam());
  ASSERT_TRUE(rig.driver);
  double pan = 0.1;
  for (FaultKind kind : kAllFaults) {
    SCOPED_TRACE(to_string(kind));
    const auto before = rig.driver->stats();
    rig.emulator->faults().inject_next(kind);
    pan += 0.05;
    Status s = rig.driver->move_to(pan, 0.1);
    ASSERT_TRUE(s.ok()) << s.to_string();
    auto p = rig.driver->position();
    ASSERT_TRUE(p.ok()) << p.status().to_string();
    EXPECT_NEAR(p->pan_rad, pan, deg(0.013));
    const auto after = rig.driver->stats();
    EXPECT_EQ(after.recovered, before.recovered + 1) << to_string(after);
    EXPECT_EQ(after.failed, 0u) << to_string(after);
  }
  EXPECT_EQ(rig.emulator->faults().injected(), kAllFaults.size());
  if (GetParam() == Link::tcp) {
    EXPECT_GE(rig.driver->stats().reconnects, 1u);
  }
}

INSTANTIATE_TEST_SUITE_P(Links, PtuDriverTest, ::testing::Values(Link::pty, Link::tcp),
                         [](const auto& p) { return p.param == Link::pty ? "pty" : "tcp"; });

TEST(PtuDriver, ReportsDeviceErrorsWithTheCommand) {
  // A unit with narrower limits than its emulator claims would refuse: talk raw to see the text.
  auto [drv_end, dev_end] = make_pipe_pair("ptu pipe");
  auto clock = std::make_shared<FastClock>();
  auto backing = std::make_shared<testing::FakePtu>(clock);
  auto emu = PtuEmulator::create(backing, std::move(dev_end), clock, {});
  ASSERT_TRUE(emu.ok());
  ASSERT_TRUE(drv_end->write(std::string("ED PP99999 ")).ok());
  FrameReader reader('\n');
  auto echo_line = reader.next(*drv_end, 1.0);
  ASSERT_TRUE(echo_line.ok());
  EXPECT_EQ(to_string(*echo_line), "ED *\r\n");
  auto err = reader.next(*drv_end, 1.0);
  ASSERT_TRUE(err.ok());
  EXPECT_EQ(to_string(*err), "! Maximum allowable Pan position exceeded\r\n");
}

TEST(PtuDriver, FailsClearlyWhenNothingAnswers) {
  auto [drv_end, dev_end] = make_pipe_pair("silent pipe");
  PtuDriverOptions o;
  o.link = testing::fast_link();
  o.link.retries = 1;
  o.link.drain_quiet_s = 0.01;
  auto d = PtuDriver::connect(std::move(drv_end), std::make_shared<FastClock>(), o);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::timeout) << d.status().to_string();
  EXPECT_NE(d.status().message().find("after 2 attempts"), std::string::npos)
      << d.status().message();
}

}  // namespace
}  // namespace ldv::drivers
