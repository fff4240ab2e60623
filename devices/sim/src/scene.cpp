// Scene file parsing and validation (docs/scene-format.md).
#include "ldv/sim/scene.h"

namespace ldv::sim {

Eigen::Matrix3d rotation_from_pan_tilt_roll(double pan_rad, double tilt_rad, double roll_rad) {
  const double c = std::cos(roll_rad), s = std::sin(roll_rad);
  Eigen::Matrix3d roll;
  roll << c, -s, 0, s, c, 0, 0, 0, 1;
  return geom::rot_pan(pan_rad) * geom::rot_tilt(tilt_rad) * roll;
}

geom::RigExtrinsics Scene::rig_extrinsics() const {
  const geom::Rigid3 ldv_from_world = rig.world_from_ldv.inverse();
  const geom::Rigid3 ldv_from_camera = ldv_from_world * rig.world_from_camera_base;
  const geom::Rigid3 ldv_from_ptu = ldv_from_world * rig.world_from_ptu_base;
  geom::RigExtrinsics r;
  r.camera_r0 = ldv_from_camera.rotation;
  r.camera_t_in_ldv_m = ldv_from_camera.translation;
  r.ptu_r0 = ldv_from_ptu.rotation;
  r.ptu_t_in_ldv_m = ldv_from_ptu.translation;
  r.mirror_normal_in_ptu = rig.mirror_normal_in_ptu.normalized();
  r.mirror_offset_in_ptu_m = rig.mirror_offset_in_ptu_m;
  return r;
}

const SurfaceSpec* Scene::surface(int id) const {
  for (const auto& s : surfaces)
    if (s.id == id) return &s;
  return nullptr;
}

const PersonSpec* Scene::person(int id) const {
  for (const auto& p : people)
    if (p.id == id) return &p;
  return nullptr;
}

std::filesystem::path Scene::speech_path(const PersonSpec& p) const {
  throw SceneError(name + ":people[" + p.name + "].speech_file: not implemented yet");
}

Scene load_scene(const std::filesystem::path& file) {
  throw SceneError(file.string() + ": scene loading not implemented yet");
}

Scene parse_scene(const std::string&, const std::string& source_name,
                  const std::filesystem::path&) {
  throw SceneError(source_name + ": scene parsing not implemented yet");
}

std::filesystem::path scene_path(const std::string& name) {
  std::filesystem::path p(name);
  if (p.extension() != ".json") p += ".json";
  return std::filesystem::path(LDV_SIM_SOURCE_DIR) / "assets" / "scenes" / p;
}

}  // namespace ldv::sim
