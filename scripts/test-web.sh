#!/usr/bin/env bash
# The app's plumbing tests (web-infra): sources, Web Serial (against a JS fake of navigator.serial), the
# calibration library in localStorage, and the worker protocol and client, natively and in headless Chromium
# (wasm-bindgen-test). Assumes `bash scripts/setup.sh --all` has run (wasm32 target, wasm-bindgen-test-runner,
# chromium + chromedriver). Idempotent: nothing outside target/ is written.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
export CHROMEDRIVER="${CHROMEDRIVER:-/usr/bin/chromedriver}"
export WASM_BINDGEN_TEST_TIMEOUT="${WASM_BINDGEN_TEST_TIMEOUT:-300}"

printf '\n==== web plumbing, native (source, storage, worker modules)\n'
cargo test -p imu-lab-web --lib -- source:: storage:: worker::

printf '\n==== web plumbing in headless Chromium (web_serial, web_storage, web_worker)\n'
cargo test --profile wasm-test -p imu-lab-web --target wasm32-unknown-unknown --test web_serial --test web_storage --test web_worker
