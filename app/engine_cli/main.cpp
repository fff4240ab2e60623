// ldv-engine: the headless engine (render, mission, calibrate, devices probe, ...). Each
// sub-command lives in its own file in this folder.
#include "cli/registry.h"

int main(int argc, char** argv) {
  return ldv::cli::run_main("engine", "ldv-engine: headless vision-aided LDV engine", argc, argv);
}
