#!/usr/bin/env bash
# One ldv-workstation run under xvfb-run (1280x800) that must end normally (exit 0: no crash, no
# hang), then CHECKER's checks on the statistics it wrote (check_run.cpp).
# Usage: run_check.sh WORKSTATION CHECKER DIR FRAMES MAX_FPS [workstation args...] --check [checks...]
# The run plays tests/ui/idle_session.txt unless the arguments give a --script, so no layout file
# is written to the user's config dir.
set -euo pipefail
ws="$1" checker="$2" dir="$3" frames="$4" max_fps="$5"
shift 5
ws_args=() checks=()
while [ $# -gt 0 ] && [ "$1" != "--check" ]; do ws_args+=("$1"); shift; done
[ $# -gt 0 ] && shift
checks=("$@")
if ! command -v xvfb-run >/dev/null 2>&1; then
  echo "xvfb-run not installed: GUI test skipped"
  exit 77
fi
script=()
case " ${ws_args[*]:-} " in *" --script "*) ;; *) script=(--script "$(dirname "$0")/idle_session.txt") ;; esac
rm -rf "$dir"
mkdir -p "$dir"
rc=0
xvfb-run -a -s "-screen 0 1280x800x24" "$ws" "${script[@]}" --frames "$frames" \
  --screenshot-dir "$dir" --stats-json "$dir/stats.json" --max-fps "$max_fps" ${ws_args[@]+"${ws_args[@]}"} \
  >"$dir/log.txt" 2>&1 || rc=$?
cat "$dir/log.txt"
if [ "$rc" -ne 0 ]; then
  echo "ldv-workstation exited with $rc (must end normally)"
  exit 1
fi
"$checker" "$dir/stats.json" ${checks[@]+"${checks[@]}"}
