#!/usr/bin/env bash
# Sets up everything the tests need (see setup.sh --test), then runs every
# suite: unit (GoogleTest via CTest), API, end-to-end and browser (node --test).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --test

build_dir=$(realpath -m "${LEADTIME_BUILD_DIR:-build}")
echo "== unit tests (ctest)"
ctest --test-dir "$build_dir" --output-on-failure -j2
cd tests
export LEADTIME_BUILD_DIR="$build_dir"
# Two API and end-to-end files at a time (each starts programs of its own on
# ports the kernel picks); the browser files one at a time, as two pages
# rendering in software at once would slow each other's frames past their
# waits. Both suites run even when the first fails.
status=0
echo "== API and end-to-end tests (node --test)"
node --test --test-concurrency=2 api/ e2e/ || status=$?
echo "== browser tests (node --test)"
node --test --test-concurrency=1 browser/ || status=$?
exit "$status"
