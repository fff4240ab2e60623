#pragma once
// The LDV's velocity output as the host receives it: the controller's analog output (volts) sampled
// by a sound card or DAQ. velocity_m_s = volts * range_mm_s_per_v / 1000. The simulator delivers
// the same volts, so the audio pipeline cannot tell them apart.
#include <cstddef>
#include <vector>

#include "ldv/devices/status.h"

namespace ldv {

struct VelocityBlock {
  double start_time_s = 0.0;  // device time of the first sample
  double sample_rate_hz = 48000.0;
  std::vector<float> volts;         // analog output, one channel
  std::size_t dropped_samples = 0;  // samples lost before this block (overflow, gap)
};

class VelocitySource {
 public:
  virtual ~VelocitySource() = default;
  virtual double sample_rate_hz() const = 0;
  // The next `frames` samples after the previous block; waits (device time) until they exist.
  virtual Result<VelocityBlock> read(std::size_t frames, double timeout_s = 1.0) = 0;
};

}  // namespace ldv
