#pragma once
// The UI's only view of the engine: the latest published snapshot, and a queue for typed commands.
// Both calls return at once (the UI thread never waits on a device); an implementation wraps
// ldv_control's engine thread, or the demo link (demo_link.h) that fabricates snapshots.
#include "ldv/control/commands.h"
#include "ldv/control/snapshot.h"

namespace ldv::ui {

class EngineLink {
 public:
  virtual ~EngineLink() = default;
  // The most recent snapshot, or nullptr before the engine published one. Never blocks.
  virtual control::SnapshotPtr latest() = 0;
  // Enqueues one command for the engine thread. Never blocks on a device.
  virtual void push(control::Command command) = 0;
};

}  // namespace ldv::ui
