#!/usr/bin/env bash
# Sets up everything the tests need (see setup.sh --test), then runs every
# suite: unit (GoogleTest via CTest), API, end-to-end and browser (node --test).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --test

build_dir=$(realpath -m "${LEADTIME_BUILD_DIR:-build}")
echo "== unit tests (ctest)"
ctest --test-dir "$build_dir" --output-on-failure -j2
echo "== API, end-to-end and browser tests (node --test)"
cd tests
LEADTIME_BUILD_DIR="$build_dir" node --test --test-concurrency=1 api/ e2e/ browser/
