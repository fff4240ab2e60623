#include "ldv/ui/script.h"

#include <imgui.h>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>
#include <string_view>

#include "ldv/ui/actions.h"

namespace ldv::ui {
namespace {

// Each verb's number of arguments, and whether they must be numbers.
struct VerbSpec {
  std::string_view name;
  int args;
  bool numeric;
};
constexpr VerbSpec kVerbs[] = {{"click", 2, true},       {"drag", 4, true},
                               {"wheel", 3, true},       {"click_candidate", 1, false},
                               {"key", 1, false},        {"action", 1, false},
                               {"screenshot", 1, false}, {"quit", 0, false},
                               {"drag_screen", 4, true}};

const VerbSpec* find_verb(std::string_view name) {
  for (const auto& v : kVerbs)
    if (v.name == name) return &v;
  return nullptr;
}

bool is_input(const std::string& verb) {
  return verb == "click" || verb == "drag" || verb == "wheel" || verb == "click_candidate" ||
         verb == "key" || verb == "drag_screen";
}

bool parse_double(const std::string& s, double* out) {
  std::istringstream in(s);
  in >> *out;
  return in && in.peek() == EOF;
}

double num(const ScriptStep& s, std::size_t i) {
  double v = 0;
  parse_double(s.args[i], &v);
  return v;
}

}  // namespace

std::optional<std::vector<ScriptStep>> parse_script(const std::string& text, std::string* error) {
  std::vector<ScriptStep> steps;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& what) {
    if (error) *error = "line " + std::to_string(line_no) + ": " + what;
    return std::nullopt;
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string frame_text;
    if (!(words >> frame_text)) continue;
    ScriptStep step;
    step.line = line_no;
    const auto [ptr, ec] =
        std::from_chars(frame_text.data(), frame_text.data() + frame_text.size(), step.frame);
    if (ec != std::errc() || ptr != frame_text.data() + frame_text.size() || step.frame < 0)
      return fail("expected a frame number, got '" + frame_text + "'");
    if (!(words >> step.verb)) return fail("missing verb after the frame number");
    for (std::string w; words >> w;) step.args.push_back(w);
    const VerbSpec* spec = find_verb(step.verb);
    if (!spec) return fail("unknown verb '" + step.verb + "'");
    if (static_cast<int>(step.args.size()) != spec->args)
      return fail("'" + step.verb + "' takes " + std::to_string(spec->args) + " argument(s), got " +
                  std::to_string(step.args.size()));
    if (spec->numeric)
      for (const auto& a : step.args) {
        double v;
        if (!parse_double(a, &v)) return fail("'" + a + "' is not a number");
      }
    if (step.verb == "key" && !key_by_name(step.args[0]))
      return fail("unknown key '" + step.args[0] + "'");
    if (step.verb == "action" && !action_by_name(step.args[0]))
      return fail("unknown action '" + step.args[0] + "'");
    steps.push_back(std::move(step));
  }
  std::stable_sort(steps.begin(), steps.end(),
                   [](const ScriptStep& a, const ScriptStep& b) { return a.frame < b.frame; });
  return steps;
}

std::optional<std::vector<ScriptStep>> load_script(const std::string& path, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = "cannot open script '" + path + "'";
    return std::nullopt;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  auto steps = parse_script(buffer.str(), error);
  if (!steps && error) *error = path + ": " + *error;
  return steps;
}

int ScriptPlayer::last_frame() const {
  return steps_.empty() ? 0 : steps_.back().frame;
}

std::vector<ScriptStep> ScriptPlayer::commands_due(int frame) const {
  std::vector<ScriptStep> due;
  for (const auto& s : steps_)
    if (s.frame == frame && !is_input(s.verb)) due.push_back(s);
  return due;
}

void ScriptPlayer::inject_input(int frame, ImGuiIO& io, const ViewTransform& view,
                                const control::Snapshot* snap, std::vector<std::string>& errors) {
  auto click_at = [&](Vec2 screen) {
    // Hover first so ImGui sees the item under the pointer, then press, then release.
    mouse_.push_back({frame, screen, false, 0});
    mouse_.push_back({frame + 1, screen, true, 0});
    mouse_.push_back({frame + 2, screen, false, 0});
  };
  for (const auto& s : steps_) {
    if (s.frame != frame || !is_input(s.verb)) continue;
    if (s.verb == "click") {
      click_at(view.to_screen({num(s, 0), num(s, 1)}));
    } else if (s.verb == "click_candidate") {
      const control::Candidate* found = nullptr;
      if (snap)
        for (const auto& c : snap->candidates)
          if (c.label == s.args[0]) found = &c;
      if (found)
        click_at(view.to_screen({found->aim.x_px, found->aim.y_px}));
      else
        errors.push_back("script line " + std::to_string(s.line) + ": no candidate '" + s.args[0] +
                         "' in the snapshot");
    } else if (s.verb == "drag" || s.verb == "drag_screen") {
      const bool image = s.verb == "drag";
      const Vec2 a = image ? view.to_screen({num(s, 0), num(s, 1)}) : Vec2{num(s, 0), num(s, 1)};
      const Vec2 b = image ? view.to_screen({num(s, 2), num(s, 3)}) : Vec2{num(s, 2), num(s, 3)};
      mouse_.push_back({frame, a, false, 0});
      constexpr int kSteps = 6;
      for (int i = 0; i <= kSteps; ++i) {
        const double t = static_cast<double>(i) / kSteps;
        mouse_.push_back({frame + 1 + i, {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)}, true, 0});
      }
      mouse_.push_back({frame + 2 + kSteps, b, false, 0});
    } else if (s.verb == "wheel") {
      mouse_.push_back({frame, view.to_screen({num(s, 0), num(s, 1)}), mouse_down_,
                        static_cast<float>(num(s, 2))});
    } else if (s.verb == "key") {
      const int key = *key_by_name(s.args[0]);
      keys_.push_back({frame, key, true});
      keys_.push_back({frame + 1, key, false});
    }
  }
  float wheel = 0;
  for (const auto& e : mouse_)
    if (e.frame == frame) {
      mouse_pos_ = e.screen;
      mouse_down_ = e.down;
      wheel += e.wheel;
    }
  std::erase_if(mouse_, [&](const MouseEvent& e) { return e.frame <= frame; });
  io.MousePos = ImVec2(static_cast<float>(mouse_pos_.x), static_cast<float>(mouse_pos_.y));
  for (bool& down : io.MouseDown) down = false;
  io.MouseDown[0] = mouse_down_;
  io.MouseWheel = wheel;
  io.MouseWheelH = 0;
  for (const auto& k : keys_)
    if (k.frame == frame && k.key >= 0 && k.key < static_cast<int>(IM_ARRAYSIZE(io.KeysDown)))
      io.KeysDown[k.key] = k.down;
  std::erase_if(keys_, [&](const KeyEvent& k) { return k.frame <= frame; });
}

}  // namespace ldv::ui
