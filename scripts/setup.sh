#!/usr/bin/env bash
# Installs what is missing on a Debian 12 machine (Debian packages, npm
# packages), then builds the programs and the console. Safe to run again:
# each step does only what is not done yet.
#
#   scripts/setup.sh          what the demo needs
#   scripts/setup.sh --test   also what the test suites need (Chromium, sqlite3)
set -euo pipefail
cd "$(dirname "$0")/.."

want_test_deps=0
for arg in "$@"; do
  case "$arg" in
    --test) want_test_deps=1 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown option '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

say() { printf '\033[1m[setup]\033[0m %s\n' "$*"; }

packages=(build-essential cmake ninja-build lld pkg-config ccache curl
  libboost-dev libeigen3-dev libopencv-dev nlohmann-json3-dev libssl-dev libsqlite3-dev
  libcli11-dev libspdlog-dev libgtest-dev libgmock-dev libbenchmark-dev libsdl2-dev libspnav-dev libminizip-dev zlib1g-dev)
[ "$want_test_deps" = 1 ] && packages+=(chromium sqlite3 iproute2)
# Node.js 20 is expected on the machine; only a machine without any gets Debian's.
command -v node >/dev/null 2>&1 || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed$' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  say "installing Debian packages: ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

node_major=$(node -p 'process.versions.node.split(".")[0]' 2>/dev/null || echo 0)
if [ "$node_major" -lt 20 ]; then
  echo "setup.sh: the console's build (Vite 8) needs Node.js 20 or newer; this machine has $(node --version 2>/dev/null || echo none)" >&2
  exit 1
fi

# npm packages, from the committed lock files, only when the lock changed.
npm_install() {
  local dir=$1
  if [ ! -f "$dir/node_modules/.package-lock.json" ] || [ "$dir/package-lock.json" -nt "$dir/node_modules/.package-lock.json" ]; then
    say "installing npm packages in $dir/"
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
  fi
}
npm_install web
[ "$want_test_deps" = 1 ] && npm_install tests

build_dir=${LEADTIME_BUILD_DIR:-build}
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# ccache keys on the compiler's command line, which names the sources by
# absolute path; with the repository as its base directory those paths are
# relative, so a fresh clone in another folder (as CI makes one) reuses the
# objects an earlier build of the same sources left in the cache.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
# Ninja compiles a target's sources while the libraries it links are still
# being built; make waits for each library, leaving a core idle at the ends.
generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
# A build with debug information, for a debugger (RelWithDebInfo: -O2 -g).
# Under CI (CI set, as CI services do) the same optimisation without debug
# information, which takes about a quarter less compile time, and without the
# benchmark programs, which CI does not run.
build_options=(-DCMAKE_BUILD_TYPE=RelWithDebInfo)
case "${CI:-}" in
  ''|0|false) ;;
  *) build_options=(-DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" -DLEADTIME_BENCHMARKS=OFF) ;;
esac
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  say "configuring the build in $build_dir/ (${build_options[*]})"
  cmake -S . -B "$build_dir" "${generator[@]}" "${build_options[@]}" "${launcher[@]}" >/dev/null
fi
say "building (2 jobs)"
cmake --build "$build_dir" -j2

say "building the console (web/dist)"
(cd web && npm run --silent build >/dev/null)
say "ready: $build_dir/server/leadtime-server, $build_dir/robot_agent/leadtime-agent, web/dist/"
