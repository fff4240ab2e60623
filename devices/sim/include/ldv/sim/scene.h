#pragma once
// A simulated scene as read from a scene file (JSON, docs/scene-format.md): surfaces, people,
// background noise, the rig's true poses and the devices' true parameters. Frame W of the file:
// X right, Y down, Z forward (OpenCV-like), metres; the floor is usually y = 0, so "up" is -Y.
// Everything here is the simulator's truth: the engine never reads a Scene.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "ldv/geometry/rig.h"
#include "ldv/geometry/rotation.h"

namespace ldv::sim {

// Thrown by load_scene / parse_scene with "file:field: message", e.g.
// "corridor.json:surfaces[3].modes[0].q: must be > 0".
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// LDV return of a surface. Mean LDV level at best focus = full_scale * (1 - exp(-q)) with
// q = return_q_times_distance_m / D (retro tape ~186 m; untreated surfaces 0.7-1.3 m; NOTES 5).
struct SurfaceOptics {
  bool retro_reflective = false;
  double return_q_times_distance_m = 1.0;
};

// One resonant mode of the surface's velocity response to sound pressure; gain in (m/s)/Pa at
// resonance.
struct SurfaceMode {
  double frequency_hz = 500;
  double q = 10;
  double gain = 1e-4;
};

enum class TextureKind { none, brick, wood, noise, checker };

// Appearance. Colours are RGB in 0..1 (the renderer writes BGR). The texture is evaluated in the
// surface's own (u, v) coordinates in metres.
struct Material {
  Eigen::Vector3d color_rgb{0.7, 0.7, 0.7};
  TextureKind texture = TextureKind::none;
  Eigen::Vector3d texture_color_rgb{0.5, 0.5, 0.5};  // mortar, dark grain, second checker colour
  double texture_scale_m = 0.25;  // brick length, grain period, noise cell, checker square
  double texture_strength = 1.0;  // 0..1: how far the texture pulls towards texture_color_rgb
  double specular = 0.0;          // 0..1: a mirror-like sheen (the corridor's mirror)
};

enum class ShapeKind { quad, box };

struct SurfaceSpec {
  int id = 0;  // unique, >= 0 (ids >= kPersonIdBase are reserved for people in id maps)
  std::string name;
  ShapeKind shape = ShapeKind::quad;
  // quad: the parallelogram corner + s * edge_u + t * edge_v, s, t in [0, 1]; its normal is
  // edge_u x edge_v normalised (both sides are visible).
  Eigen::Vector3d corner_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d edge_u_world = Eigen::Vector3d::UnitX();
  Eigen::Vector3d edge_v_world = Eigen::Vector3d::UnitY();
  // box: centre, half extents along its own axes and world_from_box rotation.
  Eigen::Vector3d box_center_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_half_extents_m{0.5, 0.5, 0.5};
  Eigen::Matrix3d box_rotation = Eigen::Matrix3d::Identity();
  Material material;
  SurfaceOptics optics;
  std::vector<SurfaceMode> modes;
  double mobility_m_s_per_pa = 1e-6;  // broadband (non-resonant) part of the response
};

struct Waypoint {
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();  // feet, on the floor
  double speed_m_s = 1.2;  // walking speed from this waypoint to the next
  double pause_s = 0.0;    // standing time on arrival at this waypoint
};

struct TalkInterval {
  double start_s = 0;
  double end_s = 0;
};

struct PersonSpec {
  int id = 0;
  std::string name;
  // Shape: a vertical capsule body (feet to shoulders) and a sphere head.
  double height_m = 1.75;
  double body_radius_m = 0.2;
  double head_radius_m = 0.11;
  Eigen::Vector3d shirt_rgb{0.8, 0.15, 0.15};
  Eigen::Vector3d trousers_rgb{0.15, 0.15, 0.3};
  Eigen::Vector3d skin_rgb{0.85, 0.65, 0.5};
  std::vector<Waypoint> path;  // at least one; walked once, or round and round if loop
  bool loop = false;
  double start_time_s = 0.0;  // when the walk starts (standing at path[0] before)
  std::string speech_file;    // relative to the scene file's folder or the repo's assets/
  double speech_level_db_spl_1m = 60;
  std::vector<TalkInterval> talking;
  double mobility_m_s_per_pa = 1e-6;  // if the beam lands on clothes (should never happen)
};

struct NoiseSourceSpec {
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();
  double level_db_spl_1m = 40;
  std::string kind = "pink";  // "pink", "hum"
  double frequency_hz = 50;   // hum fundamental
};

// A pose in W given in the file as position + orientation_deg [pan, tilt, roll]:
// world_from_x = rot_pan(pan) * rot_tilt(tilt) * rot_roll(roll) (roll about +Z), same
// conventions as ldv/geometry/rotation.h.
struct RigSpec {
  geom::Rigid3 world_from_ldv;          // L: origin at the fore lens, +Z along the emitted beam
  geom::Rigid3 world_from_camera_base;  // C at pan = tilt = 0
  geom::Rigid3 world_from_ptu_base;     // U at pan = tilt = 0
  Eigen::Vector3d mirror_normal_in_ptu{0, 0, 1};  // unit
  double mirror_offset_in_ptu_m = 0.0;            // d_U (the paper's off-centre mirror)
  double mirror_radius_m = 0.05;                  // beams meeting the plane farther out miss it
};

struct PtzParams {
  int width_px = 640;
  int height_px = 480;
  double focal_wide_px = 938.0;    // at zoom 0
  double focal_tele_px = 27450.0;  // at zoom_max
  int zoom_max = 16384;
  // focal(z) = wide * (tele/wide)^(u^zoom_law_exponent), u = z / zoom_max: a real lens is not
  // exactly exponential in its zoom position.
  double zoom_law_exponent = 1.1;
  double aspect_ratio = 1.0;           // fy / fx
  double principal_offset_x_px = 2.3;  // cx = (w-1)/2 + offset
  double principal_offset_y_px = -1.6;
  double k1_wide = -0.06;  // radial distortion at zoom 0, fading as 1/focal
  double k2_wide = 0.01;
  double frame_period_s = 1.0 / 30.0;
  double pan_speed_rad_s = geom::deg_to_rad(100.0);
  double tilt_speed_rad_s = geom::deg_to_rad(90.0);
  double pan_min_rad = geom::deg_to_rad(-170.0), pan_max_rad = geom::deg_to_rad(170.0);
  double tilt_min_rad = geom::deg_to_rad(-30.0), tilt_max_rad = geom::deg_to_rad(90.0);
  double zoom_full_travel_s = 2.5;  // wide to tele
  double serial_round_trip_s = 0.012;
  double read_noise_dn = 2.0;  // sensor noise sigma, in 0..255 units
  double exposure_gain = 1.0;  // scales the shaded colour before noise
};

struct PtuParams {
  double resolution_rad = geom::deg_to_rad(0.012857);  // D46 fine step: 46.2857 arc-s per count
  double pan_min_rad = geom::deg_to_rad(-159.0), pan_max_rad = geom::deg_to_rad(159.0);
  double tilt_min_rad = geom::deg_to_rad(-47.0), tilt_max_rad = geom::deg_to_rad(31.0);
  double max_speed_rad_s = geom::deg_to_rad(60.0);
  double default_speed_rad_s = geom::deg_to_rad(30.0);
  double accel_rad_s2 = geom::deg_to_rad(200.0);
  double settle_s = 0.05;
  double serial_round_trip_s = 0.02;  // 9600 baud command + '*' reply
};

// A point of the true LDV best-focus law (empty table: SIM-LDV's built-in Table 2 law).
struct FocusPoint {
  double distance_m = 0;
  double step = 0;
};

// Chequerboard target. Frame B: inner corner (i, j) at (i * square_m, j * square_m, 0),
// i < cols, j < rows (OpenCV's object points); the board extends one square beyond the outer
// inner corners plus a white margin; its face is the z = 0 plane, visible from both sides.
struct BoardSpec {
  bool present = false;  // placed in the scene from the start
  int cols = 9;          // inner corners
  int rows = 6;
  double square_m = 0.1;
  double margin_m = 0.05;
  geom::Rigid3 world_from_board;
  SurfaceOptics optics;  // printed paper
};

struct Scene {
  std::string name;
  std::filesystem::path file;  // where it was read from (empty when parsed from text)
  std::string source;          // name used in error messages ("corridor.json")
  std::vector<SurfaceSpec> surfaces;
  std::vector<PersonSpec> people;
  std::vector<NoiseSourceSpec> noise;
  RigSpec rig;
  PtzParams ptz;
  PtuParams ptu;
  std::vector<FocusPoint> ldv_focus_table;
  std::string ldv_params_json = "{}";  // the file's "devices.ldv" object, for the LDV model
  BoardSpec board;
  Eigen::Vector3d sky_rgb{0.05, 0.05, 0.06};
  Eigen::Vector3d light_direction_world{0.3, 1.0, 0.4};  // direction the light travels (unit)
  double ambient = 0.45;

  // The rig's true extrinsics in frame L (what calibration tries to find).
  geom::RigExtrinsics rig_extrinsics() const;
  geom::Rigid3 world_from_ldv() const { return rig.world_from_ldv; }
  const SurfaceSpec* surface(int id) const;  // nullptr if no such surface
  const PersonSpec* person(int id) const;
  // Resolves a person's speech_file: the scene file's folder, then <repo>/assets/ and
  // <repo>/assets/speech/ (repo from LDV_SOURCE_DIR or the folders above the scene file).
  // Throws SceneError naming the person when the file is missing.
  std::filesystem::path speech_path(const PersonSpec& person) const;
};

// Reads and validates a scene file; throws SceneError("file:field: message").
Scene load_scene(const std::filesystem::path& file);
// Same from JSON text; `source_name` is used in error messages ("corridor.json").
Scene parse_scene(const std::string& json_text, const std::string& source_name,
                  const std::filesystem::path& file = {});
// The scene file a user names: a path as given when it has a folder part or exists, otherwise a
// file in <repo>/assets/scenes/ by name ("corridor" or "corridor.json").
std::filesystem::path scene_path(const std::string& name);

// world_from_x = rot_pan(pan) * rot_tilt(tilt) * rot_roll(roll), roll about +Z.
Eigen::Matrix3d rotation_from_pan_tilt_roll(double pan_rad, double tilt_rad, double roll_rad);

}  // namespace ldv::sim
