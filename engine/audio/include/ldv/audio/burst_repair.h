#pragma once
// Speckle burst repair on the raw velocity, after SpikeRepair and before any spectral step. A
// speckle event of a weak return is either a spike (a displacement jump: a short velocity pulse of
// large area) or a dropout (the carrier fades and the decoder outputs a few ms of wide-band hiss,
// NOTES section 5). SpikeRepair catches pulses by their sample-to-sample steps; smooth pulses and
// dropouts pass it. This stage looks at the speech band instead: the signal band-passed to
// 300-3000 Hz, its energy in short blocks (0.5 ms) against the median block energy of the last
// 100 ms. A run of blocks more than `threshold` times over it is a burst when it is short (no
// longer than max_burst_s: a loud onset lasts longer) and isolated: every block in the
// flank_s before and after it (1 ms away) is at least isolation times weaker than the run's mean
// (voiced speech is a train of glottal pulses, each a short loud run, but with its neighbours
// as loud). A burst is replaced, with a margin, by a straight line between the good samples
// around it. Streaming with a fixed delay (latency_samples(): the look-ahead needed to see a
// burst end and its right flank).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "ldv/audio/biquad.h"

namespace ldv::audio {

struct BurstRepairConfig {
  double threshold = 80.0;      // block energy over the running median energy (x, not dB)
  double block_s = 0.0005;      // energy block
  double history_s = 0.1;       // median over this much of the past (bursts excluded)
  double max_burst_s = 0.0055;  // longest run of loud blocks treated as a burst
  double flank_s = 0.004;       // quiet needed on both sides of a burst
  double isolation = 4.0;       // run mean energy over the loudest flank block
  double margin_before_s = 0.001;
  double margin_after_s = 0.0015;  // the band-pass rings after the burst
  double band_low_hz = 300.0, band_high_hz = 3000.0;
  bool is_valid(std::string* error) const;
};

struct BurstRepairStats {
  std::uint64_t bursts = 0;            // runs repaired
  std::uint64_t samples_repaired = 0;  // samples replaced
  std::uint64_t long_runs = 0;         // loud runs longer than max_burst_s, left alone
  std::uint64_t not_isolated = 0;      // short loud runs with loud neighbours (speech), left alone
};

class BurstRepair {
 public:
  BurstRepair(BurstRepairConfig config, double fs_hz);
  // Emits exactly in.size() samples to `out` (appended), delayed by latency_samples().
  void process(std::span<const double> in, std::vector<double>& out);
  std::size_t latency_samples() const { return delay_; }
  const BurstRepairStats& stats() const { return stats_; }
  void reset();

 private:
  void end_block(double energy);
  void decide_candidates();
  double max_energy(long long first_block, long long last_block) const;
  void repair(long long first, long long last);  // absolute sample indices, inclusive

  BurstRepairConfig config_;
  double fs_;
  std::size_t block_, history_blocks_, max_run_blocks_, flank_blocks_, before_, after_, delay_;
  BiquadCascade band_;
  std::vector<double> pending_;  // raw samples not yet emitted; pending_[0] is index base_
  long long base_ = 0;
  long long count_ = 0;  // samples received
  double block_energy_ = 0.0;
  std::size_t in_block_ = 0;
  std::vector<double> history_;  // energies of recent good blocks (ring)
  std::size_t history_next_ = 0;
  std::vector<double> scratch_;
  long long run_start_block_ = -1;  // first loud block of the current run, or -1
  long long run_blocks_ = 0;
  double run_energy_ = 0.0;
  std::vector<std::pair<long long, long long>> queued_;  // repairs waiting for their right side
  struct Candidate {
    long long start_block = 0, blocks = 0;
    double mean_energy = 0.0;
  };
  std::vector<Candidate> candidates_;  // short loud runs waiting for their right flank
  std::vector<double> energies_;       // energy of every recent block (ring, by block index)
  long long blocks_done_ = 0;
  BurstRepairStats stats_;
};

}  // namespace ldv::audio
