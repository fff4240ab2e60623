#pragma once
// The workstation's audio output for the engine's live audio: PortAudio when a sound card
// answers, else the null sink (CI, headless machines), with DeviceStates::audio_status saying
// which and why.
#include <string>

#include "ldv/control/engine_audio.h"

namespace ldv::app {

// mode: "auto" (PortAudio, falling back to the null sink), "portaudio" (the same, but the status
// calls the fallback a failure), or "null". An empty factory when the engine has no audio layer.
control::AudioSinkFactory workstation_audio_sink(const std::string& mode);

}  // namespace ldv::app
