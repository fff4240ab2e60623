// The simulated device set.
#include "ldv/sim/sim_devices.h"

#include "ldv/sim/sim_camera.h"
#include "ldv/sim/sim_ptu.h"
#if __has_include("ldv/sim/sim_ldv.h")
#include "ldv/sim/sim_ldv.h"
#define LDV_SIM_HAS_LDV 1
#endif

namespace ldv::sim {

DeviceSet make_sim_devices(std::shared_ptr<World> world, std::shared_ptr<Clock> clock,
                           std::uint64_t seed) {
  DeviceSet d;
  d.clock = clock;
  d.camera = std::make_shared<SimPtzCamera>(world, clock, seed);
  d.ptu = std::make_shared<SimPanTiltUnit>(world, clock);
#ifdef LDV_SIM_HAS_LDV
  d.ldv = make_sim_vibrometer(world, clock, seed + 1);
  d.velocity = make_sim_velocity_source(world, clock, d.ldv, seed + 2);
#endif
  return d;
}

DeviceSet make_sim_devices_from_scene(const std::filesystem::path& scene_file,
                                      std::shared_ptr<Clock> clock, std::uint64_t seed,
                                      std::shared_ptr<World>* world_out) {
  auto world = std::make_shared<World>(load_scene(scene_file), seed);
  if (world_out) *world_out = world;
  return make_sim_devices(world, std::move(clock), seed);
}

}  // namespace ldv::sim
