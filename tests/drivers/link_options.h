#pragma once
// Short real-time timeouts so that fault-recovery tests stay quick; the emulator's delay and
// silence are longer than the reply timeout (so they are real faults) and shorter than the drain
// window plus the retries (so recovery is possible).
#include "ldv/drivers/emulators/fault.h"
#include "ldv/drivers/link.h"

namespace ldv::drivers::testing {

inline LinkOptions fast_link() {
  LinkOptions l;
  l.reply_timeout_s = 0.3;
  l.retries = 3;
  l.drain_quiet_s = 0.25;
  l.drain_max_s = 1.5;
  return l;
}

inline FaultOptions fast_faults() {
  FaultOptions f;
  f.delay_s = 0.45;
  f.silence_s = 0.4;
  return f;
}

}  // namespace ldv::drivers::testing
