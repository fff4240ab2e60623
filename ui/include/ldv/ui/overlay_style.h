#pragma once
// Colours and sizes of the live-view overlays. Shared with the GUI test's checker, which looks for
// these colours at the positions the engine reported; keep them distinct from anything the camera
// feed is likely to show (saturated, not skin or wall tones).
#include <cstdint>

namespace ldv::ui::style {

struct Rgb {
  std::uint8_t r, g, b;
};

inline constexpr Rgb kRegionBoundary{0, 230, 255};   // cyan
inline constexpr Rgb kCandidate{255, 230, 0};        // yellow
inline constexpr Rgb kChosenCandidate{255, 140, 0};  // orange
inline constexpr Rgb kTrack{255, 0, 255};            // magenta
inline constexpr Rgb kDetectedSpot{0, 255, 0};       // green
inline constexpr Rgb kPredictedSpot{60, 120, 255};   // blue
inline constexpr Rgb kEpipolar{255, 255, 255};       // white
inline constexpr Rgb kNoGo{255, 30, 30};             // red
inline constexpr Rgb kZoneDraft{255, 30, 30};

// Screen-pixel sizes (independent of the view zoom so markers stay readable).
inline constexpr float kSpotRingRadius = 11.0f;
inline constexpr float kSpotRingThickness = 3.0f;
inline constexpr float kPredictedRingRadius = 16.0f;
inline constexpr float kCandidateRadius = 7.0f;
inline constexpr float kCandidateThickness = 3.0f;
inline constexpr float kTrackThickness = 3.0f;
inline constexpr float kNoGoThickness = 3.0f;

}  // namespace ldv::ui::style
