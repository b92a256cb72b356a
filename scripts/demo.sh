#!/usr/bin/env bash
# Sets up (see setup.sh), then runs the demo: a simulated robot agent and the
# session server, with the database under ./var/. Ctrl-C stops both.
#
#   LEADTIME_HTTP_PORT   console and API port      (default 8080)
#   LEADTIME_AGENT_PORT  simulated agent UDP port  (default 7100)
#   LEADTIME_MAP         world map of the robot's room, for both programs (default shared/data/maps/office.map);
#                        a catching room (a map with an arm, shared/data/maps/catching.map) makes the agent a
#                        simulated catching site that throws a ball every LEADTIME_THROW_PERIOD
#                        seconds (default 5) at the arm, caught automatically unless you steer it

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
map=${LEADTIME_MAP:-shared/data/maps/office.map}
agent_map=(--map "$map")
catching=
if grep -q '^arm ' "$map" 2>/dev/null; then
  catching=1
  agent_map+=(--auto-throw-period "${LEADTIME_THROW_PERIOD:-5}")
  echo "demo: $map is a catching room: the agent simulates the launcher, cameras and arm"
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
  --agent "127.0.0.1:$agent_port" --link-key var/link.key --map "$map" --open-practice ${LEADTIME_SERVER_ARGS:-} > >(tee var/server.out) &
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
  "$build_dir/web/bridge/leadtime-bridge" --server "127.0.0.1:$http_port" --session "$session" \
    --device "$LEADTIME_BRIDGE" ${LEADTIME_BRIDGE_ARGS:-} > var/bridge.out &
  pids+=($!)
  echo "demo: haptic bridge ($LEADTIME_BRIDGE) on session $session; its status lines go to var/bridge.out"
fi
echo
echo "  Leadtime console: http://127.0.0.1:$http_port/"
if [ -z "$catching" ]; then
  echo "  (simulated robot in ${map#shared/data/maps/}; drive with the arrow keys or WASD, or drag on the pad)"
else
  echo "  (simulated catching site of ${map#shared/data/maps/}: a throw every ${LEADTIME_THROW_PERIOD:-5} s, caught"
  echo "   automatically; drag on the pad or hold the arrow keys to move the can yourself;"
  echo "   more throws: curl -X POST http://127.0.0.1:$http_port/api/sessions/ID/throws)"
fi
if [ -s var/experimenter.token ]; then
  echo "  experimenter pages: http://127.0.0.1:$http_port/experimenter.html?token=$(head -n1 var/experimenter.token)"
fi
echo "  experimenter token (studies, subjects, exports): var/experimenter.token"
echo "  (the demo is an open practice room: anyone may make and drive sessions; docs/access.md)"
echo "  data: var/leadtime.db   stop: Ctrl-C"
echo
wait -n "${pids[@]}"
