#include "engine_wiring.h"

#include <functional>

#include "ldv/ui/demo_link.h"

namespace ldv::app {

EngineHandle start_engine(const EngineOptions& options) {
  EngineHandle h;
  if (!options.demo) {
    // ldv_control's engine is not in this build yet.
    h.error = "the engine (ldv_control) is not part of this build; starting the demo link instead";
  }
  auto demo = std::make_unique<ui::DemoLink>(!options.lockstep);
  if (options.lockstep) {
    ui::DemoLink* raw = demo.get();
    h.on_frame = [raw] { raw->step(); };
  }
  h.link = std::move(demo);
  h.description = "demo link (fabricated snapshots)";
  return h;
}

}  // namespace ldv::app
