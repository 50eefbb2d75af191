#!/usr/bin/env bash
# Runs imu-lab's benchmarks and prints their tables: calibrations, position filter and wire decoder, natively
# and in wasm (headless Chromium), and the app's Live-screen frame time and release wasm sizes.
# and the firmware emulator's speed per scenario (emulated s per wall s).
# Usage: bash scripts/bench.sh [native|wasm|web|firmware|all]   (default all). Installs what is missing first.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
what=${1:-all}
bash scripts/setup.sh --all >/dev/null
export CHROMEDRIVER=/usr/bin/chromedriver
export WASM_BINDGEN_TEST_TIMEOUT=900

step() { printf '\n==== %s\n' "$*"; }

if [ "$what" = native ] || [ "$what" = all ]; then
  for b in crates/imu-core/benches/*.rs; do
    [ -f "$b" ] || continue
    name=$(basename "$b" .rs)
    step "native: imu-core bench $name"
    cargo bench -q -p imu-core --bench "$name"
  done
  if ls crates/imu-wire/benches/*.rs >/dev/null 2>&1; then
    step "native: imu-wire decoder"
    cargo bench -q -p imu-wire
  fi
fi

if [ "$what" = wasm ] || [ "$what" = all ]; then
  for t in crates/imu-core/tests/wasm_bench*.rs; do
    [ -f "$t" ] || continue
    name=$(basename "$t" .rs)
    step "wasm (headless Chromium, release): imu-core $name"
    cargo test --release -p imu-core --target wasm32-unknown-unknown --test "$name" -- --nocapture
  done
  if [ -f scripts/bench-wire.sh ]; then
    step "wasm: imu-wire decoder"
    bash scripts/bench-wire.sh
  fi
fi

if [ "$what" = web ] || [ "$what" = all ]; then
  if [ -f scripts/bench-web.sh ]; then
    step "web: Live screen frame time and wasm sizes"
    bash scripts/bench-web.sh
  fi
fi

if [ "$what" = firmware ] || [ "$what" = all ]; then
  step "firmware emulator: emulated seconds per wall second, per scenario and I2C mode"
  (cd firmware && cargo build -q --release)
  if grep -q '^baud-921600' firmware/Cargo.toml; then
    (cd firmware && cargo build -q --release --features baud-921600 --target-dir target/baud-921600)
  fi
  python3 firmware/emu/bench.py --seconds 2
fi
