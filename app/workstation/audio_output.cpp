#include "audio_output.h"

#if __has_include("ldv/audio/portaudio_io.h")
#include "ldv/audio/portaudio_io.h"
#define LDV_WORKSTATION_HAS_PORTAUDIO 1
#endif

namespace ldv::app {

control::AudioSinkFactory workstation_audio_sink(const std::string& mode) {
  if (mode == "null")
    return [](const std::shared_ptr<Clock>& clock) {
      return control::make_null_audio_sink(clock, "null sink (--audio null)");
    };
#ifdef LDV_WORKSTATION_HAS_PORTAUDIO
  const bool required = mode == "portaudio";
  return [required](const std::shared_ptr<Clock>& clock) {
    audio::PortAudioSinkConfig c;
    c.sample_rate_hz = 48000.0;
    // Above the engine's queue limit (EngineAudioOptions::max_queued_s, 0.2 s), so the engine's
    // writes always fit and never wait for the callback.
    c.buffer_s = 0.3;
    c.prefill_s = 0.05;
    auto sink = audio::PortAudioSink::open(c);
    if (sink) {
      control::AudioSinkChoice choice;
      choice.status = "ok";
      choice.sink = std::shared_ptr<audio::AudioSink>(std::move(*sink));
      return choice;
    }
    return control::make_null_audio_sink(
        clock, std::string(required ? "PortAudio failed" : "no sound card") + ": null sink (" +
                   sink.status().to_string() + ")");
  };
#else
  return [](const std::shared_ptr<Clock>& clock) {
    return control::make_null_audio_sink(clock, "no PortAudio in this build: null sink");
  };
#endif
}

}  // namespace ldv::app
