#include <gtest/gtest.h>
#include <imgui.h>

#include "ldv/ui/actions.h"
#include "ldv/ui/script.h"

namespace ldv::ui {
namespace {

TEST(Script, ParsesStepsInFrameOrder) {
  std::string error;
  const auto steps = parse_script(
      "# comment\n20 screenshot b\n5 click 10 20  # pick\n\n7 key F3\n9 action focus_fast\n30 "
      "quit\n",
      &error);
  ASSERT_TRUE(steps) << error;
  ASSERT_EQ(steps->size(), 5u);
  EXPECT_EQ((*steps)[0].frame, 5);
  EXPECT_EQ((*steps)[0].verb, "click");
  EXPECT_EQ((*steps)[0].args, (std::vector<std::string>{"10", "20"}));
  EXPECT_EQ((*steps)[3].verb, "screenshot");
  EXPECT_EQ((*steps)[3].line, 2);
}

TEST(Script, RejectsBadLinesWithTheLineNumber) {
  const std::pair<const char*, const char*> cases[] = {
      {"5 click 10\n", "line 1: 'click' takes 2 argument(s), got 1"},
      {"1 quit\nx click 1 2\n", "line 2: expected a frame number, got 'x'"},
      {"3 jump\n", "line 1: unknown verb 'jump'"},
      {"3 click 1 abc\n", "line 1: 'abc' is not a number"},
      {"3 key NOPE\n", "line 1: unknown key 'NOPE'"},
      {"3 action fly\n", "line 1: unknown action 'fly'"},
  };
  for (const auto& [text, want] : cases) {
    std::string error;
    EXPECT_FALSE(parse_script(text, &error)) << text;
    EXPECT_EQ(error, want) << text;
  }
}

TEST(Script, MissingFileIsAnErrorNotACrash) {
  std::string error;
  EXPECT_FALSE(load_script("/nonexistent/script.txt", &error));
  EXPECT_EQ(error, "cannot open script '/nonexistent/script.txt'");
}

// The player turns an image-pixel click into hover, press, release at the mapped screen point.
TEST(Script, ClickBecomesMouseEventsAtTheViewMapping) {
  std::string error;
  auto steps = parse_script("2 click 480 270\n4 key F\n", &error);
  ASSERT_TRUE(steps) << error;
  ScriptPlayer player(*steps);
  ViewTransform view;
  view.set_canvas({0, 40}, {960, 540});
  view.set_image(960, 540);
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  std::vector<std::string> errors;
  std::vector<bool> down;
  std::vector<bool> key_f;
  for (int f = 0; f < 7; ++f) {
    player.inject_input(f, io, view, nullptr, errors);
    down.push_back(io.MouseDown[0]);
    key_f.push_back(io.KeysDown['F']);
    if (f == 3) {
      EXPECT_FLOAT_EQ(io.MousePos.x, 480.0f);
      EXPECT_FLOAT_EQ(io.MousePos.y, 40.0f + 270.0f);
    }
  }
  ImGui::DestroyContext();
  EXPECT_TRUE(errors.empty());
  EXPECT_EQ(down, (std::vector<bool>{false, false, false, true, false, false, false}));
  EXPECT_EQ(key_f, (std::vector<bool>{false, false, false, false, true, false, false}));
}

TEST(Script, DragScreenUsesWindowPixelsNotTheViewMapping) {
  std::string error;
  auto steps = parse_script("0 drag_screen 1000 9 700 129\n", &error);
  ASSERT_TRUE(steps) << error;
  ScriptPlayer player(*steps);
  ViewTransform view;  // zoomed and offset: must not matter for window pixels
  view.set_canvas({100, 50}, {400, 300});
  view.set_image(960, 540);
  view.zoom_about({300, 200}, 3.0);
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  std::vector<std::string> errors;
  std::vector<float> xs, ys;
  std::vector<bool> down;
  for (int f = 0; f < 10; ++f) {
    player.inject_input(f, io, view, nullptr, errors);
    xs.push_back(io.MousePos.x);
    ys.push_back(io.MousePos.y);
    down.push_back(io.MouseDown[0]);
  }
  ImGui::DestroyContext();
  EXPECT_TRUE(errors.empty());
  // Hover at the start, press there, move in 6 steps to the end, release at the end.
  EXPECT_FLOAT_EQ(xs[0], 1000.0f);
  EXPECT_FLOAT_EQ(ys[0], 9.0f);
  EXPECT_FLOAT_EQ(xs[1], 1000.0f);
  EXPECT_FLOAT_EQ(xs[4], 850.0f);
  EXPECT_FLOAT_EQ(ys[4], 69.0f);
  EXPECT_FLOAT_EQ(xs[9], 700.0f);
  EXPECT_FLOAT_EQ(ys[9], 129.0f);
  EXPECT_EQ(down,
            (std::vector<bool>{false, true, true, true, true, true, true, true, false, false}));
}

TEST(Script, UnknownCandidateIsReported) {
  std::string error;
  auto steps = parse_script("0 click_candidate L7\n", &error);
  ASSERT_TRUE(steps) << error;
  ScriptPlayer player(*steps);
  control::Snapshot snap;
  snap.candidates.push_back({});
  snap.candidates.back().label = "L1";
  ImGui::CreateContext();
  std::vector<std::string> errors;
  player.inject_input(0, ImGui::GetIO(), ViewTransform{}, &snap, errors);
  ImGui::DestroyContext();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0], "script line 1: no candidate 'L7' in the snapshot");
}

}  // namespace
}  // namespace ldv::ui
