#!/usr/bin/env bash
# GUI test: ldv-workstation WORKSTATION plays SCRIPT for FRAMES frames under xvfb-run (1280x800),
# writing screenshots to DIR; then CHECKER compares them with the snapshots they were drawn from.
# Usage: run_gui_test.sh WORKSTATION CHECKER SCRIPT DIR FRAMES [workstation args...]
set -euo pipefail
ws="$1" checker="$2" script="$3" dir="$4" frames="$5"
shift 5
if ! command -v xvfb-run >/dev/null 2>&1; then
  echo "xvfb-run not installed: GUI test skipped"
  exit 77
fi
rm -rf "$dir"
mkdir -p "$dir"
xvfb-run -a -s "-screen 0 1280x800x24" \
  "$ws" --script "$script" --frames "$frames" --screenshot-dir "$dir" --max-fps 0 "$@"
"$checker" "$dir"
