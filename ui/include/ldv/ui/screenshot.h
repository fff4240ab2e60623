#pragma once
// Saves what the UI drew: the back buffer (glReadPixels -> PNG), the camera frame the snapshot held
// (<name>_frame.png) and a JSON sidecar (<name>.json) with the view mapping and where the engine
// said everything was, so a checker can compare pixels at the overlay positions.
#include <string>

namespace ldv::ui {

class Workstation;

// Call after ImGui rendering and before swapping buffers. Returns false and sets `error` on
// failure.
bool save_screenshot(const std::string& dir, const std::string& name, int framebuffer_w,
                     int framebuffer_h, const Workstation& ws, std::string* error);

}  // namespace ldv::ui
