#pragma once
// The simulated device set: PTZ camera and PTU (SIM-WORLD) plus the vibrometer and its velocity
// output (SIM-LDV), all sharing one World and one Clock.
#include <cstdint>
#include <filesystem>
#include <memory>

#include "ldv/devices/clock.h"
#include "ldv/devices/device_set.h"
#include "ldv/sim/world.h"

namespace ldv::sim {

// Same seed, same scene, same calls: same frames, levels and samples.
DeviceSet make_sim_devices(std::shared_ptr<World> world, std::shared_ptr<Clock> clock,
                           std::uint64_t seed);

// Convenience: load the scene file, build the World and the devices. `world_out` (optional)
// receives the World for truth access in tests. Throws SceneError on a bad file.
DeviceSet make_sim_devices_from_scene(const std::filesystem::path& scene_file,
                                      std::shared_ptr<Clock> clock, std::uint64_t seed,
                                      std::shared_ptr<World>* world_out = nullptr);

}  // namespace ldv::sim
