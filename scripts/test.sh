#!/usr/bin/env bash
# Sets up everything the tests need (see setup.sh --test), then runs every
# suite: unit (GoogleTest via CTest), API, end-to-end and browser (node --test).
# Each stage ends with a line saying how long it took.
set -euo pipefail
cd "$(dirname "$0")/.."

stage_start=$SECONDS
stage_done() {
  echo "== $1 took $((SECONDS - stage_start)) s"
  stage_start=$SECONDS
}

scripts/setup.sh --test
stage_done "set-up and build"

build_dir=$(realpath -m "${LEADTIME_BUILD_DIR:-build}")
echo "== unit tests (ctest)"
ctest --test-dir "$build_dir" --output-on-failure -j2
stage_done "unit tests"
cd tests
export LEADTIME_BUILD_DIR="$build_dir"
# Two files at a time in each node suite: each file starts programs of its
# own on ports the kernel picks, and each browser file one Chromium of its
# own; the tests' waits follow events, with deadlines that only bound a hang,
# so two files rendering in software at once slow each other without failing.
# Both suites run even when the first fails.
status=0
echo "== API and end-to-end tests (node --test)"
node --test --test-concurrency=2 api/ e2e/ || status=$?
stage_done "API and end-to-end tests"
echo "== browser tests (node --test)"
node --test --test-concurrency=2 browser/ || status=$?
stage_done "browser tests"
exit "$status"
