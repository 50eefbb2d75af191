#!/usr/bin/env bash
# Runs every imu-lab test: native, wasm in headless Chromium, firmware build, end-to-end.
# Installs what is missing first (scripts/setup.sh). Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
bash scripts/setup.sh --all

step() { printf '\n==== %s\n' "$*"; }

if [ -f firmware/Cargo.toml ]; then
  # crates/board-emu runs these ELFs in the emulator (firmware/emu) during the workspace tests.
  step "firmware ELFs for the emulator (115200 baud, and 921600 baud / 1 kHz)"
  (cd firmware && cargo build --release)
  if grep -q '^baud-921600' firmware/Cargo.toml; then
    (cd firmware && cargo build --release --features baud-921600 --target-dir target/baud-921600)
  else
    echo "firmware/Cargo.toml has no baud-921600 feature: the emulator's 'fast' scenario will fail"
  fi
fi

step "native tests (workspace)"
cargo test --workspace

step "wasm tests in headless Chromium (imu-core)"
export CHROMEDRIVER=/usr/bin/chromedriver
export WASM_BINDGEN_TEST_TIMEOUT=600
cargo test --profile wasm-test -p imu-core --target wasm32-unknown-unknown --test wasm

step "web app: sources, Web Serial fake, storage, worker (native and headless Chromium)"
bash scripts/test-web.sh

step "web app: component tests and end-to-end (trunk build --release, Playwright)"
bash scripts/test-e2e.sh

if [ -f firmware/Cargo.toml ]; then
  step "firmware build (thumbv7em-none-eabihf)"
  (cd firmware && cargo build --release)
fi

step "all tests passed"
