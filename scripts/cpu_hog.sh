#!/usr/bin/env bash
# Runs a command while busy loops keep every core (or N of them) busy at nice
# 0, to check that the tests hold on a loaded machine (docs/testing.md):
#
#   scripts/cpu_hog.sh [-n N] COMMAND [ARG...]
#
# Prints the load average before and after; the loops end with the command
# (or when this script is interrupted). The exit status is the command's.
set -euo pipefail

loops=$(nproc)
if [ "${1:-}" = "-n" ]; then
  loops=$2
  shift 2
fi
if [ $# -eq 0 ]; then
  sed -n '2,8p' "$0"
  exit 2
fi

pids=()
stop_loops() {
  [ ${#pids[@]} -eq 0 ] || kill "${pids[@]}" 2>/dev/null || true
  pids=()
}
trap stop_loops EXIT
trap 'exit 130' INT TERM

for _ in $(seq "$loops"); do
  # A subshell spinning on a builtin: one core's worth of work, no I/O.
  (while :; do :; done) &
  pids+=("$!")
done
echo "[cpu_hog] $loops busy loops (pids ${pids[*]}); load average $(cut -d' ' -f1-3 /proc/loadavg)"
status=0
"$@" || status=$?
echo "[cpu_hog] load average at the end $(cut -d' ' -f1-3 /proc/loadavg)"
exit "$status"
