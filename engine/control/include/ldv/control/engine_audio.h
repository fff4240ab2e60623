#pragma once
// Live audio in the engine: while the engine listens (the mission's listening phase, or after a
// manual PickSurface that converged and focused), the velocity blocks go through the voice
// pipeline (ldv_audio), the enhanced audio is played on a sink and measured for the snapshot's
// AudioView, and recorded on request (<stem>_raw.wav: velocity in m/s; <stem>_audio.wav: the
// enhanced audio). Everything runs on the engine thread and never waits on the sound card: a
// block that does not fit the sink's queue is dropped (counted), not waited for.
// Built without ldv_audio, the class still exists: it reports "no audio layer in this build".
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "ldv/control/commands.h"
#include "ldv/control/snapshot.h"
#include "ldv/devices/device_set.h"

namespace ldv::audio {
class AudioSink;
}

namespace ldv::control {

// What the engine plays on. `status` goes to DeviceStates::audio_status ("ok" or why not, e.g.
// "no sound card: null sink").
struct AudioSinkChoice {
  std::shared_ptr<audio::AudioSink> sink;
  std::string status = "ok";
};
// Called once when the engine is built. Empty (the default): a null sink on the devices' clock.
using AudioSinkFactory = std::function<AudioSinkChoice(const std::shared_ptr<Clock>& clock)>;
// The null sink the engine uses by default (ldv_audio's NullSink on `clock`, 48 kHz, a 0.25 s
// queue); empty sink when the build has no audio layer.
AudioSinkChoice make_null_audio_sink(const std::shared_ptr<Clock>& clock,
                                     const std::string& status = "null sink");

struct EngineAudioOptions {
  // Longest audio kept queued in the sink; what does not fit is dropped (never waited for). Keep
  // it below the sink's buffer (NullSink 0.25 s from make_null_audio_sink; the workstation opens
  // PortAudio with 0.3 s).
  double max_queued_s = 0.2;
  double waveform_s = 0.1;            // AudioView::waveform span
  std::size_t waveform_points = 800;  // decimated (signed peak per bucket)
  double spectrum_max_hz = 8000.0;    // AudioView::spectrum_db covers 0 .. this
  double playing_hold_s = 0.5;        // "playing" while a block came within this time
  double idle_block_s = 1.0 / 15.0;   // velocity read per idle tick when listening manually
};

class EngineAudio {
 public:
  using LogFn = std::function<void(const std::string& level, const std::string& text)>;
  EngineAudio(DeviceSet devices, const AudioSinkFactory& factory, LogFn log,
              EngineAudioOptions options = {});
  ~EngineAudio();  // closes open recordings (final WAV headers)
  EngineAudio(const EngineAudio&) = delete;
  EngineAudio& operator=(const EngineAudio&) = delete;

  // One velocity block: pipeline, sink, meters, recorders; updates `view`.
  void on_block(const VelocityBlock& block, AudioView& view, DeviceStates& devices);
  // Before each snapshot: "playing" lapses when no block came for playing_hold_s of device time.
  void refresh(AudioView& view, DeviceStates& devices, double now_s);

  // Manual listening (after a PickSurface): idle ticks read the velocity source.
  void begin_idle_listening();
  void end_idle_listening();
  bool idle_listening() const { return idle_listening_; }
  // Called before every command: any action other than audio/settings ends manual listening.
  void before_command(const Command& command);
  // One idle tick while listening manually: reads one block (waits device time for it) and
  // processes it. Stops listening when the laser is off or the velocity source fails.
  void idle_tick(AudioView& view, DeviceStates& devices);

  void set_playback(const SetPlayback& c, AudioView& view);
  void start_recording(const StartRecording& c, AudioView& view, DeviceStates& devices);
  void stop_recording(AudioView& view, const std::string& why = "stopped");
  // Re-reads the LDV's velocity range into the pipeline (after SetVelocityRange).
  void sync_velocity_range();

  // Counters for tests and the log.
  std::uint64_t blocks() const { return blocks_; }
  std::uint64_t dropped_frames() const { return dropped_frames_; }
  const std::shared_ptr<audio::AudioSink>& sink() const { return sink_; }

  struct Impl;

 private:
  DeviceSet devices_;
  LogFn log_;
  EngineAudioOptions o_;
  std::shared_ptr<audio::AudioSink> sink_;
  std::string sink_status_;
  std::unique_ptr<Impl> impl_;
  bool idle_listening_ = false;
  std::uint64_t blocks_ = 0, dropped_frames_ = 0;
  double last_block_time_s_ = -1e300;  // device time the last block was processed
  double next_sample_time_s_ = 0.0;    // device time just after the last block's samples
};

}  // namespace ldv::control
