#include <gtest/gtest.h>

#include "fake_devices.h"
#include "ldv/drivers/emulators/polytec_emulator.h"
#include "ldv/drivers/polytec_vibrometer.h"
#include "link_options.h"

namespace ldv::drivers {
namespace {

struct LdvRig {
  std::shared_ptr<FastClock> clock = std::make_shared<FastClock>();
  std::shared_ptr<testing::FakeVibrometer> backing = std::make_shared<testing::FakeVibrometer>();
  std::unique_ptr<PolytecEmulator> emulator;
  std::unique_ptr<PolytecVibrometer> driver;
};

LdvRig make_rig() {
  LdvRig rig;
  auto pty = PtyMaster::open();
  EXPECT_TRUE(pty.ok()) << pty.status().to_string();
  const std::string path = (*pty)->slave_path();
  PolytecEmulatorOptions eo;
  eo.faults = testing::fast_faults();
  auto e = PolytecEmulator::create(rig.backing, std::move(*pty), rig.clock, eo);
  EXPECT_TRUE(e.ok());
  rig.emulator = std::move(*e);
  auto port = open_serial({path, 115200});
  EXPECT_TRUE(port.ok()) << port.status().to_string();
  PolytecOptions o;
  o.link = testing::fast_link();
  auto d = PolytecVibrometer::connect(std::move(*port), rig.clock, o);
  EXPECT_TRUE(d.ok()) << d.status().to_string();
  if (d) rig.driver = std::move(*d);
  return rig;
}

TEST(PolytecDriver, ReadsRangesAtStartAndRunsEveryCommand) {
  auto rig = make_rig();
  ASSERT_TRUE(rig.driver);
  const auto info = rig.driver->info();
  EXPECT_EQ(info.controller_name, "OFV-5000 (emulated)");
  EXPECT_EQ(info.focus.max_step, 3300);
  EXPECT_EQ(info.level_full_scale, 512);
  EXPECT_EQ(info.velocity_ranges_mm_s_per_v, (std::vector<double>{1, 2, 10, 50}));
  EXPECT_EQ(*rig.driver->signal_level_full_scale(), 512);
  ASSERT_TRUE(rig.driver->set_focus_step(2500).ok());
  EXPECT_EQ(*rig.driver->focus_step(), 2500);
  EXPECT_EQ(*rig.driver->signal_level(), 512 - 81);
  ASSERT_TRUE(rig.driver->set_laser(true).ok());
  EXPECT_TRUE(*rig.driver->laser_on());
  ASSERT_TRUE(rig.driver->set_velocity_range(1.0).ok());
  EXPECT_EQ(*rig.driver->velocity_range(), 1.0);
  ASSERT_TRUE(rig.driver->start_autofocus(AutofocusSpan::medium).ok());
  AutofocusState st = AutofocusState::searching;
  for (int i = 0; i < 10 && st == AutofocusState::searching; ++i)
    st = rig.driver->autofocus_status()->state;
  EXPECT_EQ(st, AutofocusState::found);
  EXPECT_EQ(*rig.driver->focus_step(), 2581);
  ASSERT_TRUE(rig.driver->start_autofocus_area(2000, 2500).ok());
  for (int i = 0; i < 10 && rig.driver->autofocus_status()->state == AutofocusState::searching;
       ++i) {
  }
  EXPECT_EQ(*rig.driver->focus_step(), 2500);
  EXPECT_GT(rig.driver->commands_sent(), 20u);
}

TEST(PolytecDriver, RefusesOutOfRangeBeforeSending) {
  auto rig = make_rig();
  ASSERT_TRUE(rig.driver);
  const auto before = rig.emulator->stats().requests;
  EXPECT_EQ(rig.driver->set_focus_step(4000).code(), StatusCode::out_of_range);
  EXPECT_EQ(rig.driver->start_autofocus_area(3000, 3400).code(), StatusCode::out_of_range);
  EXPECT_EQ(rig.driver->set_velocity_range(5.0).code(), StatusCode::out_of_range);
  EXPECT_EQ(rig.emulator->stats().requests, before);
}

TEST(PolytecDriver, RecoversFromEveryInjectedFault) {
  auto rig = make_rig();
  ASSERT_TRUE(rig.driver);
  int step = 1000;
  for (FaultKind kind : kAllFaults) {
    SCOPED_TRACE(to_string(kind));
    const auto before = rig.driver->stats();
    rig.emulator->faults().inject_next(kind);
    step += 100;
    Status s = rig.driver->set_focus_step(step);
    ASSERT_TRUE(s.ok()) << s.to_string();
    auto f = rig.driver->focus_step();
    ASSERT_TRUE(f.ok()) << f.status().to_string();
    EXPECT_EQ(*f, step);
    const auto after = rig.driver->stats();
    EXPECT_EQ(after.recovered, before.recovered + 1) << to_string(after);
    EXPECT_EQ(after.failed, 0u) << to_string(after);
  }
}

TEST(PolytecEmulator, StartsWithEchoAndAnswersErrors) {
  auto [drv_end, dev_end] = make_pipe_pair("ldv pipe");
  auto clock = std::make_shared<FastClock>();
  auto emu = PolytecEmulator::create(std::make_shared<testing::FakeVibrometer>(),
                                     std::move(dev_end), clock, {});
  ASSERT_TRUE(emu.ok());
  ASSERT_TRUE(drv_end->write(std::string("Get,SensorHead,0,Nothing\n")).ok());
  FrameReader reader('\n');
  EXPECT_EQ(to_string(*reader.next(*drv_end, 1.0)), "Get,SensorHead,0,Nothing\n");
  EXPECT_EQ(to_string(*reader.next(*drv_end, 1.0)), "Error: unknown property SensorHead,Nothing\n");
}

}  // namespace
}  // namespace ldv::drivers
