// ldv-bench: benchmarks that measure the system on the simulator. `ldv-bench NAME --json` prints
// one JSON object per DEVELOPERS.md. Each benchmark lives in its own file in this folder.
#include "cli/registry.h"

int main(int argc, char** argv) {
  return ldv::cli::run_main("bench", "ldv-bench: measurements of the LDV workstation", argc, argv);
}
