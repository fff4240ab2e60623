// Calibration wizard: the engine's wizard state machine (steps, instruction, progress, residuals,
// errors) with buttons for its actions; laser points are picked on the live view in click mode 4.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "panels/panel_context.h"

namespace ldv::ui {
namespace {

constexpr std::array kSteps{"intrinsics", "extrinsics", "focus curve", "validation", "save"};

void residual_plot(const std::vector<double>& residuals) {
  if (residuals.empty()) {
    ImGui::TextDisabled("residuals: none yet");
    return;
  }
  std::vector<float> values(residuals.begin(), residuals.end());
  double sum = 0, worst = 0;
  for (double r : residuals) {
    sum += r * r;
    worst = std::max(worst, std::abs(r));
  }
  char overlay[96];
  std::snprintf(overlay, sizeof overlay, "%zu residuals  rms %.3f  max %.3f", residuals.size(),
                std::sqrt(sum / static_cast<double>(residuals.size())), worst);
  ImGui::PlotHistogram("##residuals", values.data(), static_cast<int>(values.size()), 0, overlay,
                       0.0f, static_cast<float>(worst * 1.1 + 1e-9),
                       ImVec2(ImGui::GetContentRegionAvail().x, 70));
}

}  // namespace

void draw_calibration_panel(PanelContext& c) {
  place_window({400, 500, 360, 276});
  if (!ImGui::Begin("Calibration wizard")) {
    ImGui::End();
    return;
  }
  const auto& w = c.snap.wizard;
  if (!w.active) {
    ImGui::TextDisabled("wizard not running");
    ImGui::SameLine();
    if (ImGui::Button("Start [W]")) c.push(control::Wizard{control::WizardAction::start, {}});
  } else {
    if (ImGui::Button("< Back")) c.push(control::Wizard{control::WizardAction::back, {}});
    ImGui::SameLine();
    if (ImGui::Button("Accept [Enter]")) c.push(control::Wizard{control::WizardAction::accept, {}});
    ImGui::SameLine();
    if (ImGui::Button("Next > [N]")) c.push(control::Wizard{control::WizardAction::next, {}});
    ImGui::SameLine();
    if (ImGui::Button("Abort")) c.push(control::Wizard{control::WizardAction::abort, {}});
  }
  // Step list with the current one highlighted.
  for (std::size_t i = 0; i < kSteps.size(); ++i) {
    if (i) ImGui::SameLine();
    const bool current = w.active && w.step == kSteps[i];
    if (current)
      ImGui::TextColored(ImVec4(1, 0.85f, 0.2f, 1), "[%zu %s]", i + 1, kSteps[i]);
    else
      ImGui::TextDisabled("%zu %s", i + 1, kSteps[i]);
  }
  if (w.active) {
    ImGui::TextWrapped("%s", w.instruction.empty() ? "-" : w.instruction.c_str());
    char text[48];
    std::snprintf(text, sizeof text, "%s %.0f%%", w.step.c_str(), 100.0 * w.progress);
    ImGui::ProgressBar(static_cast<float>(std::clamp(w.progress, 0.0, 1.0)), ImVec2(-1, 0), text);
    const bool picking = c.ui.mode == ClickMode::wizard_pick;
    if (ImGui::RadioButton("Pick laser points on the live view [4]", picking))
      c.ui.mode = ClickMode::wizard_pick;
    ImGui::SameLine();
    // The engine's long steps (the extrinsics' laser-spot sweep, a plane grid, the autofocus)
    // stop at once and keep what they measured.
    if (ImGui::Button("Cancel")) c.push(control::CancelCurrent{});  // Esc too
  }
  residual_plot(w.residuals);
  if (!w.last_error.empty())
    ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "%s", w.last_error.c_str());
  ImGui::SetNextItemWidth(200);
  ImGui::InputText("##calib_path", c.ui.calibration_path.data(), c.ui.calibration_path.size());
  ImGui::SameLine();
  if (ImGui::Button("Save"))
    c.push(control::Wizard{control::WizardAction::save, std::string(c.ui.calibration_path.data())});
  ImGui::SameLine();
  if (ImGui::Button("Load"))
    c.push(control::Wizard{control::WizardAction::load, std::string(c.ui.calibration_path.data())});
  ImGui::End();
}

}  // namespace ldv::ui
