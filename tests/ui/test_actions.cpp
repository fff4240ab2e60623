#include <gtest/gtest.h>

#include <set>
#include <variant>

#include "ldv/ui/actions.h"
#include "ldv/ui/frame_stats.h"

namespace ldv::ui {
namespace {

struct RecordingLink final : EngineLink {
  std::vector<control::Command> pushed;
  control::SnapshotPtr latest() override { return nullptr; }
  void push(control::Command c) override { pushed.push_back(std::move(c)); }
};

TEST(Actions, NamesAndShortcutKeysAreUnique) {
  std::set<std::string> names;
  std::set<int> keys;
  for (const auto& a : action_table()) {
    EXPECT_TRUE(names.insert(a.name).second) << a.name;
    if (a.key != 0) {
      EXPECT_TRUE(keys.insert(a.key).second) << a.name << " key " << a.key;
    }
    EXPECT_EQ(action_by_name(a.name), a.action);
  }
}

TEST(Actions, UiActionsPushNothingEngineActionsPushOneCommand) {
  control::Snapshot snap;
  snap.devices.laser_on = true;
  snap.audio.recording = false;
  UiState ui;
  RecordingLink link;
  perform(Action::overlay_candidates, snap, ui, link);
  perform(Action::mode_no_go, snap, ui, link);
  EXPECT_FALSE(ui.overlays.candidates);
  EXPECT_EQ(ui.mode, ClickMode::no_go);
  EXPECT_TRUE(link.pushed.empty());

  perform(Action::toggle_laser, snap, ui, link);
  perform(Action::focus_fast, snap, ui, link);
  perform(Action::toggle_record, snap, ui, link);
  ASSERT_EQ(link.pushed.size(), 3u);
  ASSERT_TRUE(std::holds_alternative<control::SetLaser>(link.pushed[0]));
  EXPECT_FALSE(std::get<control::SetLaser>(link.pushed[0]).on);  // it was on: turn it off
  ASSERT_TRUE(std::holds_alternative<control::Focus>(link.pushed[1]));
  EXPECT_EQ(std::get<control::Focus>(link.pushed[1]).strategy, control::FocusStrategy::fast);
  ASSERT_TRUE(std::holds_alternative<control::StartRecording>(link.pushed[2]));
  EXPECT_EQ(std::get<control::StartRecording>(link.pushed[2]).path_stem, "recordings/take");
}

TEST(Actions, EveryEngineIndependentActionHasAShortcutAndHelpTogglesTheWindow) {
  // The help window lists action_table(); the common actions must have keys.
  for (Action a :
       {Action::mode_surface, Action::mode_seed, Action::mode_no_go, Action::toggle_automatic,
        Action::focus_fast, Action::toggle_laser, Action::toggle_record, Action::view_reset,
        Action::wizard_start, Action::toggle_help}) {
    EXPECT_NE(info(a).key, 0) << info(a).name;
    EXPECT_STRNE(info(a).key_label, "") << info(a).name;
  }
  EXPECT_EQ(key_by_name("H"), info(Action::toggle_help).key);
  control::Snapshot snap;
  UiState ui;
  RecordingLink link;
  EXPECT_FALSE(ui.show_help);
  perform(Action::toggle_help, snap, ui, link);
  EXPECT_TRUE(ui.show_help);
  perform(Action::toggle_help, snap, ui, link);
  EXPECT_FALSE(ui.show_help);
  EXPECT_TRUE(link.pushed.empty());
}

TEST(FrameStats, MedianAndP95AreNearestRank) {
  FrameStats st(100);
  for (int i = 1; i <= 20; ++i) st.add_frame_ms(i);
  EXPECT_DOUBLE_EQ(st.median_ms(), 10.0);
  EXPECT_DOUBLE_EQ(st.p95_ms(), 19.0);
  EXPECT_DOUBLE_EQ(st.last_ms(), 20.0);
}

TEST(FrameStats, WindowForgetsOldFrames) {
  FrameStats st(4);
  for (double ms : {100.0, 100.0, 1.0, 2.0, 3.0, 4.0}) st.add_frame_ms(ms);
  EXPECT_DOUBLE_EQ(st.percentile_ms(1.0), 4.0);
  EXPECT_EQ(st.frames(), 6u);
}

TEST(FrameStats, CountsDistinctSnapshotsPerSecond) {
  FrameStats st;
  // 61 frames over 1 s seeing 31 distinct ticks (each shown twice): 30 new snapshots per second.
  for (int f = 0; f <= 60; ++f) st.saw_snapshot(static_cast<std::uint64_t>(f / 2), f / 60.0);
  EXPECT_EQ(st.distinct_snapshots(), 31u);
  EXPECT_NEAR(st.snapshots_per_s(), 30.0, 1e-9);
}

}  // namespace
}  // namespace ldv::ui
