#!/usr/bin/env bash
# The window layout persists between runs: run 1 drags the Devices window by its title bar and
# quits (ImGui writes the layout file at shutdown, in the per-user path under XDG_CONFIG_HOME, whose
# folder does not exist yet); run 2 moves nothing and must draw the window where run 1 left it.
# Usage: run_layout_test.sh WORKSTATION CHECKER DIR
set -euo pipefail
ws="$1" checker="$2" dir="$3"
here="$(dirname "$0")"
rm -rf "$dir"
mkdir -p "$dir"
export XDG_CONFIG_HOME="$dir/config"  # absent: the workstation must create it
common=(--ini user --demo --lockstep)
"$here/run_check.sh" "$ws" "$checker" "$dir/run1" 40 0 --script "$here/layout_move.txt" "${common[@]}" \
  --check --frames 40 --ini-exists --window-moved Devices 760 0
test -f "$XDG_CONFIG_HOME/ldv-workstation/imgui.ini"
grep -A2 '^\[Window\]\[Devices\]' "$XDG_CONFIG_HOME/ldv-workstation/imgui.ini"
"$here/run_check.sh" "$ws" "$checker" "$dir/run2" 20 0 --script "$here/idle_session.txt" "${common[@]}" \
  --check --frames 20 --window-as Devices "$dir/run1/stats.json" --window-moved Devices 760 0
