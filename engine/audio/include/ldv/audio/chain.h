#pragma once
// The live audio path, one block per step(): velocity source -> pipeline -> (recorders, meter) ->
// sink. Synchronous and thread-free like the pipeline; the engine's audio thread calls step() in a
// loop with its stop token (or run()), so tests and benchmarks drive it directly.
#include <memory>
#include <stop_token>
#include <string>

#include "ldv/audio/meter.h"
#include "ldv/audio/pipeline.h"
#include "ldv/audio/recorder.h"
#include "ldv/audio/sink.h"
#include "ldv/devices/velocity_source.h"

namespace ldv::audio {

struct AudioChainConfig {
  PipelineConfig pipeline;
  std::size_t block_frames = 384;  // 8 ms at 48 kHz: one enhancer hop at 16 kHz
  double read_timeout_s = 1.0;
  std::string raw_recording_path;    // empty: no raw recording
  std::string audio_recording_path;  // empty: no enhanced-audio recording
};

struct AudioChainStats {
  std::uint64_t blocks = 0;
  std::uint64_t read_errors = 0;
  double audio_s = 0.0;  // audio time processed
};

class AudioChain {
 public:
  // sink may be null (process and record only).
  static Result<std::unique_ptr<AudioChain>> create(AudioChainConfig config,
                                                    std::shared_ptr<VelocitySource> source,
                                                    std::shared_ptr<AudioSink> sink);
  // Reads one block, processes, records, meters and plays it.
  Status step(std::stop_token stop = {});
  // step() until audio_s >= duration_s, an error, or stop.
  Status run(double duration_s, std::stop_token stop = {});

  VoicePipeline& pipeline() { return pipeline_; }
  const LiveMeter& meter() const { return meter_; }
  const AudioChainStats& stats() const { return stats_; }
  AudioSink* sink() { return sink_.get(); }
  // Output of the last step (what went to the sink).
  const std::vector<float>& last_output() const { return out_; }

 private:
  AudioChain(AudioChainConfig config, std::shared_ptr<VelocitySource> source,
             std::shared_ptr<AudioSink> sink);
  AudioChainConfig config_;
  std::shared_ptr<VelocitySource> source_;
  std::shared_ptr<AudioSink> sink_;
  VoicePipeline pipeline_;
  LiveMeter meter_;
  std::unique_ptr<WavRecorder> raw_, audio_;
  std::vector<float> out_;
  AudioChainStats stats_;
};

}  // namespace ldv::audio
