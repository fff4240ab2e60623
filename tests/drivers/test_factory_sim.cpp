// The factory with the simulator behind the emulators: the emulated device set answers like the
// simulated one, and the probe reports every device.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "ldv/drivers/make_devices.h"

#if __has_include("ldv/sim/sim_devices.h")
namespace ldv::drivers {
namespace {

DeviceConfig emulated_config() {
  auto c = load_device_config(std::string(LDV_SOURCE_DIR) + "/assets/devices/emulated.json");
  EXPECT_TRUE(c.ok()) << c.status().to_string();
  // The loader finds the file's relative scene path from the file's folder's parents.
  EXPECT_TRUE(std::filesystem::path(c->scene).is_absolute() || std::filesystem::exists(c->scene))
      << c->scene;
  return *c;
}

TEST(DeviceFactorySim, EmulatedDevicesBehaveLikeTheSimulatedOnes) {
  const DeviceConfig ec = emulated_config();
  DeviceConfig sc = ec;
  sc.ptu.mode = sc.camera.mode = sc.ldv.mode = DeviceMode::sim;
  auto emu = make_devices(ec);
  ASSERT_TRUE(emu.ok()) << emu.status().to_string();
  auto sim = make_devices(sc);
  ASSERT_TRUE(sim.ok()) << sim.status().to_string();
  for (DeviceSet* d : {&*emu, &*sim}) {
    ASSERT_TRUE(d->complete());
    ASSERT_TRUE(d->ptu->move_to(0.04, -0.01).ok());
    ASSERT_TRUE(d->ptu->await_motion(30).ok());
    ASSERT_TRUE(d->ldv->set_focus_step(2700).ok());
  }
  auto pe = emu->ptu->position(), ps = sim->ptu->position();
  ASSERT_TRUE(pe.ok() && ps.ok());
  auto le = emu->ptu->limits(), ls = sim->ptu->limits();
  // Both quantise to the PTU's counts; the emulated resolution is the one the unit reports (4
  // decimals).
  EXPECT_NEAR(pe->pan_rad, ps->pan_rad, 2 * ls->pan_resolution_rad);
  EXPECT_NEAR(pe->tilt_rad, ps->tilt_rad, 2 * ls->tilt_resolution_rad);
  EXPECT_NEAR(le->pan_max_rad, ls->pan_max_rad, ls->pan_resolution_rad);
  EXPECT_EQ(*emu->ldv->focus_step(), *sim->ldv->focus_step());
  EXPECT_EQ(emu->ldv->focus_range()->max_step, sim->ldv->focus_range()->max_step);
  EXPECT_EQ(*emu->ldv->signal_level_full_scale(), *sim->ldv->signal_level_full_scale());
  ASSERT_TRUE(emu->camera->move_to(0.02, 0.01).ok());
  auto ce = emu->camera->position();
  ASSERT_TRUE(ce.ok()) << ce.status().to_string();
  EXPECT_NEAR(ce->pan_rad, 0.02, 0.075 * M_PI / 180.0);
  auto fe = emu->camera->grab(2.0);
  ASSERT_TRUE(fe.ok()) << fe.status().to_string();
  EXPECT_EQ(fe->image_bgr.cols, sim->camera->limits()->width_px);
  EXPECT_GT(emu->velocity->sample_rate_hz(), 0.0);
}

TEST(DeviceFactorySim, ProbeReportsEveryEmulatedDevice) {
  const auto reports = probe_devices(emulated_config());
  ASSERT_EQ(reports.size(), 4u);
  for (const auto& r : reports) {
    EXPECT_TRUE(r.ok) << r.device << ": " << r.status;
    if (r.device != "velocity") {
      EXPECT_EQ(r.mode, "emulated");
      EXPECT_GT(r.link.requests, 0u) << r.device;
      EXPECT_FALSE(r.facts.empty()) << r.device;
    }
  }
}

}  // namespace
}  // namespace ldv::drivers
#endif
