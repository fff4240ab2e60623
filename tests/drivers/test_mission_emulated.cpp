// The automatic mission through the real drivers and the emulators (assets/devices/emulated.json:
// PTU and LDV over pseudo-terminals, the camera over VISCA/UDP on loopback), against the same
// seeded mission on the simulated devices directly: both reach listening, the surfaces both
// measured agree in distance, and each chooses one the other measured. The truth in the emulated
// report comes from the simulated world behind the emulators.
#if __has_include("sim_mission.h")
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "sim_mission.h"

namespace ldv::app {
namespace {

SimMissionConfig config(std::uint64_t seed) {
  SimMissionConfig c;
  c.scene = "corridor";
  c.seed = seed;
  c.mission.duration_s = 30;
  c.mission.max_listen_s = 0.3;  // listening is the same code either way; keep the test short
  return c;
}

const control::MissionCandidate* chosen(const SimMissionResult& r) {
  if (r.report.selections.empty()) return nullptr;
  const auto& s = r.report.selections.front();
  return s.chosen >= 0 ? &s.candidates[std::size_t(s.chosen)] : nullptr;
}

std::string chosen_truth(const SimMissionResult& r) {
  if (r.report.selections.empty() || r.truth.empty()) return "";
  const int k = r.report.selections.front().chosen;
  return k >= 0 && std::size_t(k) < r.truth.front().size() ? r.truth.front()[std::size_t(k)].surface
                                                           : "";
}

TEST(MissionEmulated, MeasuresTheSameSurfacesAsTheDirectSimulator) {
  constexpr std::uint64_t kSeed = 3;
  auto direct = run_sim_mission(config(kSeed));
  ASSERT_TRUE(direct.ok()) << direct.status().to_string();
  SimMissionConfig ec = config(kSeed);
  ec.devices_config = std::string(LDV_SOURCE_DIR) + "/assets/devices/emulated.json";
  auto emulated = run_sim_mission(ec);
  ASSERT_TRUE(emulated.ok()) << emulated.status().to_string();

  EXPECT_TRUE(direct->report.status.ok()) << direct->report.status.to_string();
  EXPECT_TRUE(emulated->report.status.ok()) << emulated->report.status.to_string();
  // It went through the drivers: every device but the velocity input is emulated and answered.
  EXPECT_EQ(emulated->devices.ptu.rfind("emulated", 0), 0u) << emulated->devices.ptu;
  EXPECT_EQ(emulated->devices.camera.rfind("emulated", 0), 0u) << emulated->devices.camera;
  EXPECT_EQ(emulated->devices.ldv.rfind("emulated", 0), 0u) << emulated->devices.ldv;
  EXPECT_NE(emulated->devices.link_stats.find("requests="), std::string::npos);
  EXPECT_EQ(emulated->devices.link_stats.find("requests=0 "), std::string::npos)
      << emulated->devices.link_stats;

  ASSERT_FALSE(direct->report.selections.empty());
  ASSERT_FALSE(emulated->report.selections.empty());
  const auto* a = chosen(*direct);
  const auto* b = chosen(*emulated);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_GE(direct->report.selections.front().listening_s, 0.0);
  EXPECT_GE(emulated->report.selections.front().listening_s, 0.0);
  // The surfaces both measured agree in distance, by the truth behind each device set (the
  // labels are ranks and may differ). Spots differ by the protocols' quantisation (VISCA counts
  // of 0.075 deg move the view, the PTU reports its resolution to 4 decimals), so distances on a
  // surface differ by centimetres. Which of two close walls is chosen may differ: the level reads
  // sample the spot while the PTU sweeps it, so the links' latency moves the spots read, and the
  // speckle there decides between walls 20 % apart. Each run chooses a surface the other measured.
  const auto measured = [](const SimMissionResult& r) {
    std::map<std::string, double> distance_by_surface;
    const auto& cands = r.report.selections.front().candidates;
    for (std::size_t i = 0; i < cands.size() && !r.truth.empty() && i < r.truth.front().size(); ++i)
      if (cands[i].focus_step && cands[i].distance_m && r.truth.front()[i].hit)
        distance_by_surface[r.truth.front()[i].surface] = *cands[i].distance_m;
    return distance_by_surface;
  };
  const auto da = measured(*direct), db = measured(*emulated);
  EXPECT_FALSE(da.empty());
  int common = 0;
  for (const auto& [surface, d] : da) {
    if (!db.count(surface)) continue;
    ++common;
    EXPECT_NEAR(d, db.at(surface), 0.5) << surface;
  }
  EXPECT_GE(common, 2);
  const std::string sa = chosen_truth(*direct), sb = chosen_truth(*emulated);
  EXPECT_TRUE(db.count(sa)) << "direct chose " << a->label << " (" << sa << ")";
  EXPECT_TRUE(da.count(sb)) << "emulated chose " << b->label << " (" << sb << ")";

  // The emulated report's truth is the simulated world's: the triangulated distance of each
  // measured candidate is within a few eq. 9 error bars of it.
  ASSERT_FALSE(emulated->truth.empty());
  int with_truth = 0;
  const auto& cands = emulated->report.selections.front().candidates;
  for (std::size_t i = 0; i < cands.size() && i < emulated->truth.front().size(); ++i) {
    const auto& t = emulated->truth.front()[i];
    if (!t.hit || !cands[i].distance_m || !cands[i].distance_error_m) continue;
    ++with_truth;
    EXPECT_NEAR(*cands[i].distance_m, t.distance_m, 4 * *cands[i].distance_error_m + 0.05)
        << cands[i].label << " on " << t.surface;
  }
  EXPECT_GT(with_truth, 0);
}

}  // namespace
}  // namespace ldv::app
#endif
