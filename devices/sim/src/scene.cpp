// Scene file parsing and validation (docs/scene-format.md). Every error names the file and the
// field: "corridor.json:surfaces[3].modes[0].q: must be > 0". Unknown keys are errors too, so a
// typo never silently falls back to a default.
#include "ldv/sim/scene.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "ldv/sim/world.h"

namespace ldv::sim {

namespace {

using nlohmann::json;

// A JSON value with the path that led to it, for error messages.
class Node {
 public:
  Node(const json& j, std::string source, std::string path)
      : j_(j), source_(std::move(source)), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& message) const {
    throw SceneError(source_ + ":" + (path_.empty() ? std::string("(top level)") : path_) + ": " +
                     message);
  }
  const json& raw() const { return j_; }
  const std::string& path() const { return path_; }
  bool has(const std::string& key) const { return j_.is_object() && j_.contains(key); }

  Node at(const std::string& key) const {
    if (!j_.is_object()) fail("must be an object");
    if (!j_.contains(key)) child_path_fail(key, "missing");
    return Node(j_.at(key), source_, join(key));
  }
  Node at(std::size_t i) const {
    return Node(j_.at(i), source_, path_ + "[" + std::to_string(i) + "]");
  }
  std::size_t size() const { return j_.size(); }

  void expect_object(const std::set<std::string>& allowed) const {
    if (!j_.is_object()) fail("must be an object");
    for (const auto& [k, v] : j_.items()) {
      (void)v;
      if (k == "comment" || (!k.empty() && k[0] == '_')) continue;
      if (!allowed.count(k)) child_path_fail(k, "unknown key");
    }
  }
  void expect_array() const {
    if (!j_.is_array()) fail("must be an array");
  }

  double number() const {
    if (!j_.is_number()) fail("must be a number");
    const double v = j_.get<double>();
    if (!std::isfinite(v)) fail("must be finite");
    return v;
  }
  int integer() const {
    if (!j_.is_number_integer()) fail("must be an integer");
    return j_.get<int>();
  }
  bool boolean() const {
    if (!j_.is_boolean()) fail("must be true or false");
    return j_.get<bool>();
  }
  std::string string() const {
    if (!j_.is_string()) fail("must be a string");
    return j_.get<std::string>();
  }
  Eigen::Vector3d vec3() const {
    if (!j_.is_array() || j_.size() != 3) fail("must be an array of 3 numbers");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = at(std::size_t(i)).number();
    return v;
  }
  Eigen::Vector3d color() const {
    const Eigen::Vector3d c = vec3();
    for (int i = 0; i < 3; ++i)
      if (c[i] < 0 || c[i] > 1) fail("colour components must be in [0, 1]");
    return c;
  }

  // Optional typed fields with checks.
  double num(const std::string& key, double fallback) const {
    return has(key) ? at(key).number() : fallback;
  }
  double positive(const std::string& key, double fallback) const {
    if (!has(key)) return fallback;
    const double v = at(key).number();
    if (!(v > 0)) at(key).fail("must be > 0");
    return v;
  }
  double non_negative(const std::string& key, double fallback) const {
    if (!has(key)) return fallback;
    const double v = at(key).number();
    if (v < 0) at(key).fail("must be >= 0");
    return v;
  }
  double degrees(const std::string& key, double fallback_rad) const {
    return has(key) ? geom::deg_to_rad(at(key).number()) : fallback_rad;
  }

 private:
  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  [[noreturn]] void child_path_fail(const std::string& key, const std::string& message) const {
    throw SceneError(source_ + ":" + join(key) + ": " + message);
  }

  const json& j_;
  std::string source_;
  std::string path_;
};

Eigen::Vector3d unit_or_fail(const Node& n) {
  const Eigen::Vector3d v = n.vec3();
  if (v.norm() < 1e-9) n.fail("must not be the zero vector");
  return v.normalized();
}

// "position" + "orientation_deg" [pan, tilt, roll] -> world_from_x.
geom::Rigid3 parse_pose(const Node& n) {
  geom::Rigid3 pose;
  pose.translation = n.at("position").vec3();
  if (n.has("orientation_deg")) {
    const Eigen::Vector3d o = n.at("orientation_deg").vec3();
    pose.rotation = rotation_from_pan_tilt_roll(geom::deg_to_rad(o[0]), geom::deg_to_rad(o[1]),
                                                geom::deg_to_rad(o[2]));
  }
  return pose;
}

TextureKind parse_texture_kind(const Node& n) {
  const std::string s = n.string();
  if (s == "none") return TextureKind::none;
  if (s == "brick") return TextureKind::brick;
  if (s == "wood") return TextureKind::wood;
  if (s == "noise") return TextureKind::noise;
  if (s == "checker") return TextureKind::checker;
  n.fail("unknown texture '" + s + "' (none, brick, wood, noise, checker)");
}

Material parse_material(const Node& s) {
  Material m;
  if (s.has("color")) m.color_rgb = s.at("color").color();
  if (s.has("specular")) {
    m.specular = s.at("specular").number();
    if (m.specular < 0 || m.specular > 1) s.at("specular").fail("must be in [0, 1]");
  }
  if (s.has("texture")) {
    const Node t = s.at("texture");
    t.expect_object({"kind", "color", "scale_m", "strength"});
    m.texture = parse_texture_kind(t.at("kind"));
    if (t.has("color")) m.texture_color_rgb = t.at("color").color();
    m.texture_scale_m = t.positive("scale_m", m.texture_scale_m);
    if (t.has("strength")) {
      m.texture_strength = t.at("strength").number();
      if (m.texture_strength < 0 || m.texture_strength > 1)
        t.at("strength").fail("must be in [0, 1]");
    }
  }
  return m;
}

SurfaceOptics parse_optics(const Node& o) {
  o.expect_object({"retro_reflective", "q_times_distance_m"});
  SurfaceOptics optics;
  if (o.has("retro_reflective")) optics.retro_reflective = o.at("retro_reflective").boolean();
  optics.return_q_times_distance_m =
      o.positive("q_times_distance_m", optics.retro_reflective ? 186.0 : 1.0);
  return optics;
}

SurfaceSpec parse_surface(const Node& s, int index) {
  s.expect_object({"id", "name", "type", "corner", "edge_u", "edge_v", "center", "size",
                   "orientation_deg", "color", "texture", "specular", "optics", "modes",
                   "mobility_m_s_per_pa"});
  SurfaceSpec out;
  out.id = s.has("id") ? s.at("id").integer() : index;
  if (out.id < 0 || out.id >= kBoardId) s.at("id").fail("must be in [0, 999998]");
  out.name = s.has("name") ? s.at("name").string() : "surface " + std::to_string(out.id);
  const std::string type = s.at("type").string();
  if (type == "quad") {
    out.shape = ShapeKind::quad;
    out.corner_world = s.at("corner").vec3();
    out.edge_u_world = s.at("edge_u").vec3();
    out.edge_v_world = s.at("edge_v").vec3();
    if (out.edge_u_world.norm() < 1e-6) s.at("edge_u").fail("must not be zero");
    if (out.edge_v_world.norm() < 1e-6) s.at("edge_v").fail("must not be zero");
    if (out.edge_u_world.cross(out.edge_v_world).norm() <
        1e-6 * out.edge_u_world.norm() * out.edge_v_world.norm())
      s.at("edge_v").fail("must not be parallel to edge_u");
  } else if (type == "box") {
    out.shape = ShapeKind::box;
    out.box_center_world = s.at("center").vec3();
    const Eigen::Vector3d size = s.at("size").vec3();
    for (int i = 0; i < 3; ++i)
      if (!(size[i] > 0)) s.at("size").fail("all three sizes must be > 0");
    out.box_half_extents_m = 0.5 * size;
    if (s.has("orientation_deg")) {
      const Eigen::Vector3d o = s.at("orientation_deg").vec3();
      out.box_rotation = rotation_from_pan_tilt_roll(geom::deg_to_rad(o[0]), geom::deg_to_rad(o[1]),
                                                     geom::deg_to_rad(o[2]));
    }
  } else {
    s.at("type").fail("must be \"quad\" or \"box\"");
  }
  out.material = parse_material(s);
  if (s.has("optics")) out.optics = parse_optics(s.at("optics"));
  if (s.has("modes")) {
    const Node modes = s.at("modes");
    modes.expect_array();
    for (std::size_t i = 0; i < modes.size(); ++i) {
      const Node m = modes.at(i);
      m.expect_object({"frequency_hz", "q", "gain"});
      SurfaceMode mode;
      (void)m.at("frequency_hz");  // required: throws "missing"
      mode.frequency_hz = m.positive("frequency_hz", mode.frequency_hz);
      mode.q = m.positive("q", mode.q);
      mode.gain = m.non_negative("gain", mode.gain);
      out.modes.push_back(mode);
    }
  }
  out.mobility_m_s_per_pa = s.non_negative("mobility_m_s_per_pa", out.mobility_m_s_per_pa);
  return out;
}

PersonSpec parse_person(const Node& p, int index) {
  p.expect_object({"id", "name", "height_m", "body_radius_m", "head_radius_m", "shirt_color",
                   "trousers_color", "skin_color", "path", "loop", "start_time_s", "speech_file",
                   "level_db_spl_1m", "talking", "mobility_m_s_per_pa"});
  PersonSpec out;
  out.id = p.has("id") ? p.at("id").integer() : index;
  if (out.id < 0) p.at("id").fail("must be >= 0");
  out.name = p.has("name") ? p.at("name").string() : "person " + std::to_string(out.id);
  out.height_m = p.positive("height_m", out.height_m);
  out.body_radius_m = p.positive("body_radius_m", out.body_radius_m);
  out.head_radius_m = p.positive("head_radius_m", out.head_radius_m);
  if (out.height_m < 2 * out.head_radius_m + 2 * out.body_radius_m)
    p.at("height_m").fail("too small for the body and head radii");
  if (p.has("shirt_color")) out.shirt_rgb = p.at("shirt_color").color();
  if (p.has("trousers_color")) out.trousers_rgb = p.at("trousers_color").color();
  if (p.has("skin_color")) out.skin_rgb = p.at("skin_color").color();
  const Node path = p.at("path");
  path.expect_array();
  if (path.size() == 0) path.fail("needs at least one waypoint");
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Node w = path.at(i);
    w.expect_object({"position", "speed_m_s", "pause_s"});
    Waypoint wp;
    wp.position_world = w.at("position").vec3();
    wp.speed_m_s = w.positive("speed_m_s", wp.speed_m_s);
    wp.pause_s = w.non_negative("pause_s", wp.pause_s);
    out.path.push_back(wp);
  }
  if (p.has("loop")) out.loop = p.at("loop").boolean();
  out.start_time_s = p.non_negative("start_time_s", 0.0);
  if (p.has("speech_file")) out.speech_file = p.at("speech_file").string();
  out.speech_level_db_spl_1m = p.num("level_db_spl_1m", out.speech_level_db_spl_1m);
  if (out.speech_level_db_spl_1m < 0 || out.speech_level_db_spl_1m > 130)
    p.at("level_db_spl_1m").fail("must be in [0, 130] dB SPL");
  if (p.has("talking")) {
    const Node t = p.at("talking");
    t.expect_array();
    double last_end = -1e300;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const Node iv = t.at(i);
      if (!iv.raw().is_array() || iv.size() != 2) iv.fail("must be [start_s, end_s]");
      TalkInterval ti{iv.at(0).number(), iv.at(1).number()};
      if (ti.start_s < 0) iv.at(0).fail("must be >= 0");
      if (!(ti.end_s > ti.start_s)) iv.at(1).fail("end must be after start");
      if (ti.start_s < last_end) iv.fail("intervals must be sorted and not overlap");
      last_end = ti.end_s;
      out.talking.push_back(ti);
    }
  }
  out.mobility_m_s_per_pa = p.non_negative("mobility_m_s_per_pa", out.mobility_m_s_per_pa);
  return out;
}

void parse_ptz(const Node& n, PtzParams& p) {
  n.expect_object({"width_px",
                   "height_px",
                   "focal_wide_px",
                   "focal_tele_px",
                   "zoom_max",
                   "zoom_law_exponent",
                   "aspect_ratio",
                   "principal_offset_x_px",
                   "principal_offset_y_px",
                   "k1_wide",
                   "k2_wide",
                   "frame_period_s",
                   "pan_speed_deg_s",
                   "tilt_speed_deg_s",
                   "pan_min_deg",
                   "pan_max_deg",
                   "tilt_min_deg",
                   "tilt_max_deg",
                   "zoom_full_travel_s",
                   "serial_round_trip_s",
                   "read_noise_dn",
                   "exposure_gain"});
  if (n.has("width_px")) p.width_px = n.at("width_px").integer();
  if (n.has("height_px")) p.height_px = n.at("height_px").integer();
  if (p.width_px < 16 || p.width_px > 8192) n.at("width_px").fail("must be in [16, 8192]");
  if (p.height_px < 16 || p.height_px > 8192) n.at("height_px").fail("must be in [16, 8192]");
  p.focal_wide_px = n.positive("focal_wide_px", p.focal_wide_px);
  p.focal_tele_px = n.positive("focal_tele_px", p.focal_tele_px);
  if (p.focal_tele_px < p.focal_wide_px) n.at("focal_tele_px").fail("must be >= focal_wide_px");
  if (n.has("zoom_max")) p.zoom_max = n.at("zoom_max").integer();
  if (p.zoom_max < 1) n.at("zoom_max").fail("must be >= 1");
  p.zoom_law_exponent = n.positive("zoom_law_exponent", p.zoom_law_exponent);
  p.aspect_ratio = n.positive("aspect_ratio", p.aspect_ratio);
  p.principal_offset_x_px = n.num("principal_offset_x_px", p.principal_offset_x_px);
  p.principal_offset_y_px = n.num("principal_offset_y_px", p.principal_offset_y_px);
  p.k1_wide = n.num("k1_wide", p.k1_wide);
  p.k2_wide = n.num("k2_wide", p.k2_wide);
  if (std::abs(p.k1_wide) > 0.5) n.at("k1_wide").fail("must be in [-0.5, 0.5] (mild distortion)");
  p.frame_period_s = n.positive("frame_period_s", p.frame_period_s);
  p.pan_speed_rad_s =
      geom::deg_to_rad(n.positive("pan_speed_deg_s", geom::rad_to_deg(p.pan_speed_rad_s)));
  p.tilt_speed_rad_s =
      geom::deg_to_rad(n.positive("tilt_speed_deg_s", geom::rad_to_deg(p.tilt_speed_rad_s)));
  p.pan_min_rad = n.degrees("pan_min_deg", p.pan_min_rad);
  p.pan_max_rad = n.degrees("pan_max_deg", p.pan_max_rad);
  p.tilt_min_rad = n.degrees("tilt_min_deg", p.tilt_min_rad);
  p.tilt_max_rad = n.degrees("tilt_max_deg", p.tilt_max_rad);
  if (!(p.pan_max_rad > p.pan_min_rad)) n.at("pan_max_deg").fail("must be > pan_min_deg");
  if (!(p.tilt_max_rad > p.tilt_min_rad)) n.at("tilt_max_deg").fail("must be > tilt_min_deg");
  p.zoom_full_travel_s = n.non_negative("zoom_full_travel_s", p.zoom_full_travel_s);
  p.serial_round_trip_s = n.non_negative("serial_round_trip_s", p.serial_round_trip_s);
  p.read_noise_dn = n.non_negative("read_noise_dn", p.read_noise_dn);
  p.exposure_gain = n.positive("exposure_gain", p.exposure_gain);
}

void parse_ptu(const Node& n, PtuParams& p) {
  n.expect_object({"resolution_deg", "pan_min_deg", "pan_max_deg", "tilt_min_deg", "tilt_max_deg",
                   "max_speed_deg_s", "default_speed_deg_s", "accel_deg_s2", "settle_s",
                   "serial_round_trip_s"});
  p.resolution_rad =
      geom::deg_to_rad(n.positive("resolution_deg", geom::rad_to_deg(p.resolution_rad)));
  p.pan_min_rad = n.degrees("pan_min_deg", p.pan_min_rad);
  p.pan_max_rad = n.degrees("pan_max_deg", p.pan_max_rad);
  p.tilt_min_rad = n.degrees("tilt_min_deg", p.tilt_min_rad);
  p.tilt_max_rad = n.degrees("tilt_max_deg", p.tilt_max_rad);
  if (!(p.pan_max_rad > p.pan_min_rad)) n.at("pan_max_deg").fail("must be > pan_min_deg");
  if (!(p.tilt_max_rad > p.tilt_min_rad)) n.at("tilt_max_deg").fail("must be > tilt_min_deg");
  p.max_speed_rad_s =
      geom::deg_to_rad(n.positive("max_speed_deg_s", geom::rad_to_deg(p.max_speed_rad_s)));
  p.default_speed_rad_s =
      geom::deg_to_rad(n.positive("default_speed_deg_s", geom::rad_to_deg(p.default_speed_rad_s)));
  if (p.default_speed_rad_s > p.max_speed_rad_s)
    n.at("default_speed_deg_s").fail("must be <= max_speed_deg_s");
  p.accel_rad_s2 = geom::deg_to_rad(n.positive("accel_deg_s2", geom::rad_to_deg(p.accel_rad_s2)));
  p.settle_s = n.non_negative("settle_s", p.settle_s);
  p.serial_round_trip_s = n.non_negative("serial_round_trip_s", p.serial_round_trip_s);
}

void parse_rig(const Node& n, RigSpec& rig) {
  n.expect_object({"ldv", "camera", "ptu"});
  const Node ldv = n.at("ldv");
  ldv.expect_object({"position", "orientation_deg"});
  rig.world_from_ldv = parse_pose(ldv);
  const Node cam = n.at("camera");
  cam.expect_object({"position", "orientation_deg"});
  rig.world_from_camera_base = parse_pose(cam);
  const Node ptu = n.at("ptu");
  ptu.expect_object(
      {"position", "orientation_deg", "mirror_normal", "mirror_offset_m", "mirror_radius_m"});
  rig.world_from_ptu_base = parse_pose(ptu);
  rig.mirror_normal_in_ptu = unit_or_fail(ptu.at("mirror_normal"));
  rig.mirror_offset_in_ptu_m = ptu.num("mirror_offset_m", 0.0);
  rig.mirror_radius_m = ptu.positive("mirror_radius_m", rig.mirror_radius_m);
}

void parse_board(const Node& n, BoardSpec& b) {
  n.expect_object(
      {"present", "cols", "rows", "square_m", "margin_m", "position", "orientation_deg", "optics"});
  if (n.has("present")) b.present = n.at("present").boolean();
  if (n.has("cols")) b.cols = n.at("cols").integer();
  if (n.has("rows")) b.rows = n.at("rows").integer();
  if (b.cols < 2 || b.cols > 50) n.at("cols").fail("must be in [2, 50] inner corners");
  if (b.rows < 2 || b.rows > 50) n.at("rows").fail("must be in [2, 50] inner corners");
  b.square_m = n.positive("square_m", b.square_m);
  b.margin_m = n.non_negative("margin_m", b.margin_m);
  if (n.has("position"))
    b.world_from_board = parse_pose(n);
  else if (b.present)
    (void)n.at("position");  // required when present: throws "missing"
  if (n.has("optics")) b.optics = parse_optics(n.at("optics"));
}

}  // namespace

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

namespace {

std::filesystem::path repo_root() {
  if (const char* env = std::getenv("LDV_SOURCE_DIR"); env && *env) return env;
  return LDV_SIM_SOURCE_DIR;
}

}  // namespace

std::filesystem::path Scene::speech_path(const PersonSpec& p) const {
  const std::string src = !source.empty() ? source : file.filename().string();
  int index = 0;
  for (std::size_t i = 0; i < people.size(); ++i)
    if (&people[i] == &p || people[i].id == p.id) index = int(i);
  const std::string field = src + ":people[" + std::to_string(index) + "].speech_file";
  if (p.speech_file.empty())
    throw SceneError(field + ": person '" + p.name + "' has no speech file");
  const std::filesystem::path rel(p.speech_file);
  std::vector<std::filesystem::path> candidates;
  if (rel.is_absolute())
    candidates.push_back(rel);
  else {
    if (!file.empty()) candidates.push_back(file.parent_path() / rel);
    candidates.push_back(repo_root() / "assets" / rel);
    candidates.push_back(repo_root() / "assets" / "speech" / rel);
  }
  for (const auto& c : candidates)
    if (std::filesystem::is_regular_file(c)) return c;
  std::string tried;
  for (const auto& c : candidates) tried += (tried.empty() ? "" : ", ") + c.string();
  throw SceneError(field + ": '" + p.speech_file + "' not found (tried " + tried + ")");
}

Scene parse_scene(const std::string& json_text, const std::string& source_name,
                  const std::filesystem::path& file) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {  // bad syntax, or a number out of range such as 1e999
    throw SceneError(source_name + ": not valid JSON: " + e.what());
  }
  const Node root(j, source_name, "");
  root.expect_object({"name", "description", "sky_color", "ambient", "light_direction", "rig",
                      "devices", "surfaces", "people", "noise", "board"});
  Scene s;
  s.file = file;
  s.source = source_name;
  s.name = root.has("name") ? root.at("name").string() : file.stem().string();
  if (root.has("sky_color")) s.sky_rgb = root.at("sky_color").color();
  if (root.has("ambient")) {
    s.ambient = root.at("ambient").number();
    if (s.ambient < 0 || s.ambient > 1) root.at("ambient").fail("must be in [0, 1]");
  }
  if (root.has("light_direction"))
    s.light_direction_world = unit_or_fail(root.at("light_direction"));
  else
    s.light_direction_world.normalize();
  parse_rig(root.at("rig"), s.rig);
  if (root.has("devices")) {
    const Node d = root.at("devices");
    d.expect_object({"ptz", "ptu", "ldv"});
    if (d.has("ptz")) parse_ptz(d.at("ptz"), s.ptz);
    if (d.has("ptu")) parse_ptu(d.at("ptu"), s.ptu);
    if (d.has("ldv")) {
      const Node l = d.at("ldv");
      if (!l.raw().is_object()) l.fail("must be an object");
      json rest = l.raw();
      if (l.has("focus_table")) {
        const Node t = l.at("focus_table");
        t.expect_array();
        double last_d = 0;
        for (std::size_t i = 0; i < t.size(); ++i) {
          const Node e = t.at(i);
          if (!e.raw().is_array() || e.size() != 2) e.fail("must be [distance_m, step]");
          FocusPoint fp{e.at(0).number(), e.at(1).number()};
          if (!(fp.distance_m > 0.2))
            e.at(0).fail("distance must be > 0.2 m (the lens focal length)");
          if (!(fp.distance_m > last_d)) e.at(0).fail("distances must increase");
          if (fp.step < 0 || fp.step > 3300) e.at(1).fail("step must be in [0, 3300]");
          last_d = fp.distance_m;
          s.ldv_focus_table.push_back(fp);
        }
        rest.erase("focus_table");
      }
      s.ldv_params_json = rest.dump();
    }
  }
  if (root.has("surfaces")) {
    const Node arr = root.at("surfaces");
    arr.expect_array();
    std::set<int> ids;
    for (std::size_t i = 0; i < arr.size(); ++i) {
      SurfaceSpec sp = parse_surface(arr.at(i), int(i));
      if (!ids.insert(sp.id).second)
        arr.at(i).at("id").fail("duplicate surface id " + std::to_string(sp.id));
      s.surfaces.push_back(std::move(sp));
    }
  }
  if (root.has("people")) {
    const Node arr = root.at("people");
    arr.expect_array();
    std::set<int> ids;
    for (std::size_t i = 0; i < arr.size(); ++i) {
      PersonSpec p = parse_person(arr.at(i), int(i));
      if (!ids.insert(p.id).second)
        arr.at(i).at("id").fail("duplicate person id " + std::to_string(p.id));
      s.people.push_back(std::move(p));
    }
  }
  if (root.has("noise")) {
    const Node arr = root.at("noise");
    arr.expect_array();
    for (std::size_t i = 0; i < arr.size(); ++i) {
      const Node n = arr.at(i);
      n.expect_object({"position", "level_db_spl_1m", "kind", "frequency_hz"});
      NoiseSourceSpec ns;
      ns.position_world = n.at("position").vec3();
      ns.level_db_spl_1m = n.at("level_db_spl_1m").number();
      if (ns.level_db_spl_1m < 0 || ns.level_db_spl_1m > 130)
        n.at("level_db_spl_1m").fail("must be in [0, 130] dB SPL");
      if (n.has("kind")) ns.kind = n.at("kind").string();
      if (ns.kind != "pink" && ns.kind != "hum") n.at("kind").fail("must be \"pink\" or \"hum\"");
      ns.frequency_hz = n.positive("frequency_hz", ns.frequency_hz);
      s.noise.push_back(ns);
    }
  }
  if (root.has("board")) parse_board(root.at("board"), s.board);
  return s;
}

Scene load_scene(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw SceneError(file.string() + ": cannot open scene file");
  std::stringstream buf;
  buf << in.rdbuf();
  return parse_scene(buf.str(), file.filename().string(), file);
}

std::filesystem::path scene_path(const std::string& name) {
  std::filesystem::path p(name);
  if (p.has_parent_path() || std::filesystem::exists(p)) return p;
  if (p.extension() != ".json") p += ".json";
  return repo_root() / "assets" / "scenes" / p;
}

}  // namespace ldv::sim
