#!/usr/bin/env bash
# Installs what imu-lab needs to build, serve and test, skipping whatever is already there.
# Idempotent; safe to run on a fresh machine (needs only crates.io, Debian's and npm's registries).
set -euo pipefail
cd "$(dirname "$0")/.."

TRUNK_VERSION=0.21.14
# Must equal the wasm-bindgen crate in Cargo.lock (pinned with "=" in Cargo.toml).
WASM_BINDGEN_VERSION=$(awk '/^name = "wasm-bindgen"$/{getline; gsub(/[^0-9.]/,""); print; exit}' Cargo.lock)
WASM_BINDGEN_VERSION=${WASM_BINDGEN_VERSION:-0.2.130}

want_browser=0
want_trunk=0
want_firmware=0
want_node=0
for a in "$@"; do
  case "$a" in
    --browser) want_browser=1 ;;
    --trunk) want_trunk=1 ;;
    --firmware) want_firmware=1 ;;
    --node) want_node=1 ;;
    --all) want_browser=1; want_trunk=1; want_firmware=1; want_node=1 ;;
  esac
done

log() { printf '[setup] %s\n' "$*"; }

installed_targets=$(rustup target list --installed)
need_targets=(wasm32-unknown-unknown)
[ "$want_firmware" = 1 ] && need_targets+=(thumbv7em-none-eabihf)
for t in "${need_targets[@]}"; do
  if ! grep -qx "$t" <<<"$installed_targets"; then
    log "adding rust target $t"
    rustup target add "$t"
  fi
done

export PATH="$HOME/.cargo/bin:$PATH"

# The firmware emulator (firmware/emu, run by crates/board-emu's tests): Unicorn's PyPI wheel.
UNICORN_VERSION=2.1.4
if [ "$want_firmware" = 1 ]; then
  if ! command -v python3 >/dev/null; then
    log "python3 is missing: install it (Debian: apt-get install python3 python3-pip) for the firmware emulator"
  elif ! python3 -c "import sys, unicorn; sys.exit(unicorn.__version__ != '$UNICORN_VERSION')" 2>/dev/null; then
    log "installing unicorn $UNICORN_VERSION (PyPI) for the firmware emulator"
    if ! python3 -m pip install --quiet "unicorn==$UNICORN_VERSION"; then
      log "pip could not install unicorn: install pip (Debian: apt-get install python3-pip) and rerun; the emulator tests will fail until then"
    fi
  fi
fi

if ! wasm-bindgen --version 2>/dev/null | grep -q " $WASM_BINDGEN_VERSION\$"; then
  log "installing wasm-bindgen-cli $WASM_BINDGEN_VERSION"
  # Not --locked: one of its locked dependencies is missing from the registry.
  cargo install wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION" --force
fi

if [ "$want_trunk" = 1 ] && ! trunk --version 2>/dev/null | grep -q " $TRUNK_VERSION\$"; then
  log "installing trunk $TRUNK_VERSION (about 9 minutes on 2 cores)"
  cargo install trunk --version "$TRUNK_VERSION" --locked --force
fi

# wasm-opt for Trunk's release build of the page (index.html: data-wasm-opt="s"; Trunk.toml names the version):
# npm's binaryen package (binaryen compiled to wasm, run by node), linked into ~/.cargo/bin.
BINARYEN_VERSION=132
if [ "$want_trunk" = 1 ] && ! wasm-opt --version 2>/dev/null | grep -q "^wasm-opt version $BINARYEN_VERSION "; then
  log "installing wasm-opt $BINARYEN_VERSION (npm binaryen)"
  prefix="$HOME/.local/share/imu-lab/binaryen-$BINARYEN_VERSION"
  npm install --no-audit --no-fund --prefix "$prefix" "binaryen@$BINARYEN_VERSION.0.0"
  ln -sf "$prefix/node_modules/binaryen/bin/wasm-opt" "$HOME/.cargo/bin/wasm-opt"
fi

if [ "$want_browser" = 1 ] && { [ ! -x /usr/bin/chromium ] || [ ! -x /usr/bin/chromedriver ]; }; then
  log "installing Debian chromium and chromium-driver"
  if [ "$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y chromium chromium-driver
fi

if [ "$want_node" = 1 ] && [ -f e2e/package.json ] && [ ! -d e2e/node_modules/playwright-core ]; then
  log "installing playwright-core (the Debian chromium is used; no browser download)"
  (cd e2e && npm install --no-audit --no-fund)
fi
log "ready"
