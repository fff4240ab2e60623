#pragma once
// A stand-in engine for UI development and the GUI test while (or where) ldv_control is not
// available: it fabricates snapshots of a synthetic corridor (frame, segmentation, candidates,
// a walking person, a laser spot that converges on the picked point, a focus curve, audio) and
// reacts to every command plausibly. It is not the engine and measures nothing.
#include <atomic>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "ldv/ui/engine_link.h"

namespace ldv::ui {

struct DemoWorld;

class DemoLink final : public EngineLink {
 public:
  // threaded: a std::jthread ticks at `ticks_per_s`; otherwise the owner calls step() (lockstep,
  // deterministic for scripted tests).
  explicit DemoLink(bool threaded, double ticks_per_s = 30.0);
  ~DemoLink() override;

  control::SnapshotPtr latest() override;
  void push(control::Command command) override;
  // Applies queued commands, advances one tick and publishes a snapshot.
  void step();

 private:
  std::unique_ptr<DemoWorld> world_;
  std::mutex queue_mutex_;
  std::vector<control::Command> queue_;
  std::atomic<std::shared_ptr<const control::Snapshot>> latest_;
  double tick_period_s_;
  std::jthread thread_;  // last: stops before the world goes away
};

}  // namespace ldv::ui
