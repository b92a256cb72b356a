#!/usr/bin/env bash
# Sets up (see setup.sh), then runs the demo: a simulated robot agent and the
# session server, with the database under ./var/. Ctrl-C stops both.
#
#   LEADTIME_HTTP_PORT   console and API port      (default 8080)
#   LEADTIME_AGENT_PORT  simulated agent UDP port  (default 7100)
#   LEADTIME_MAP         world map of the robot's room, for both programs (default maps/office.map);
#                        a catching room (a map with an arm, maps/catching.map) goes to the
#                        server only: the console shows the room and the arm at home

#   LEADTIME_BRIDGE      set to a device (sim, joystick, spacenav) to also run the haptic bridge on
#                        the demo's first session, e.g. LEADTIME_BRIDGE=sim
#   LEADTIME_SERVER_ARGS, LEADTIME_AGENT_ARGS  more flags, e.g.
#     LEADTIME_SERVER_ARGS="--link-emulation intercontinental" \
#     LEADTIME_AGENT_ARGS="--link-emulation intercontinental --odometry-drift 0.01" scripts/demo.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh

build_dir=${LEADTIME_BUILD_DIR:-build}
http_port=${LEADTIME_HTTP_PORT:-8080}
agent_port=${LEADTIME_AGENT_PORT:-7100}
map=${LEADTIME_MAP:-maps/office.map}
# The agent simulates only the driving robot so far, which starts at the
# origin; a catching room's origin is the arm's table.
agent_map=(--map "$map")
if grep -q '^arm ' "$map" 2>/dev/null; then
  agent_map=()
  echo "demo: $map is a catching room: the console shows it with the arm at home (no catching simulation yet)"
fi
mkdir -p var
# The link key the server and the agent sign every datagram with.
if [ ! -s var/link.key ]; then
  (umask 077 && head -c 32 /dev/urandom > var/link.key)
  echo "demo: made a new link key, var/link.key"
fi

pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT INT TERM

"$build_dir/robot_agent/leadtime-agent" --listen "127.0.0.1:$agent_port" --link-key var/link.key "${agent_map[@]}" ${LEADTIME_AGENT_ARGS:-} &
pids+=($!)
"$build_dir/server/leadtime-server" --http-port "$http_port" --db var/leadtime.db \
  --agent "127.0.0.1:$agent_port" --link-key var/link.key --map "$map" ${LEADTIME_SERVER_ARGS:-} > >(tee var/server.out) &
pids+=($!)

for _ in $(seq 1 100); do
  grep -q 'listening on http' var/server.out 2>/dev/null && break
  kill -0 "${pids[1]}" 2>/dev/null || { echo "demo: the server did not start (see above)" >&2; exit 1; }
  sleep 0.1
done
if [ -n "${LEADTIME_BRIDGE:-}" ]; then
  # A session for the bridge to drive; the console joins the newest active one.
  session=$(curl -sf -X POST -H 'Content-Type: application/json' -d '{"name":"haptic demo"}' \
    "http://127.0.0.1:$http_port/api/sessions" | sed -n 's/.*"id":\([0-9]*\).*/\1/p')
  [ -n "$session" ] || { echo "demo: could not create a session for the bridge" >&2; exit 1; }
  "$build_dir/server/bridge/leadtime-bridge" --server "127.0.0.1:$http_port" --session "$session" \
    --device "$LEADTIME_BRIDGE" ${LEADTIME_BRIDGE_ARGS:-} > var/bridge.out &
  pids+=($!)
  echo "demo: haptic bridge ($LEADTIME_BRIDGE) on session $session; its status lines go to var/bridge.out"
fi
echo
echo "  Leadtime console: http://127.0.0.1:$http_port/"
if [ ${#agent_map[@]} -gt 0 ]; then
  echo "  (simulated robot in ${map#maps/}; drive with the arrow keys or WASD, or drag on the pad)"
else
  echo "  (the catching room of ${map#maps/}, the arm at home; no ball is thrown yet)"
fi
echo "  data: var/leadtime.db   stop: Ctrl-C"
echo
wait -n "${pids[@]}"
