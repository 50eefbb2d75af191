#!/usr/bin/env bash
# Web UI tests: the component tests (wasm-bindgen-test in headless Chromium: mount a screen, click, check the
# DOM) and the end-to-end test (Playwright + Debian's Chromium against the `trunk build --release` output served
# on 127.0.0.1; screenshots in test-output/screenshots/, one copied to docs/screenshots/).
# Prints a closing "N passed, N failed" line and exits non-zero on any failure.
# Assumes scripts/setup.sh --all has run (Trunk, wasm-bindgen-cli, chromium, chromedriver, e2e/node_modules).
set -uo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
export CHROMEDRIVER="${CHROMEDRIVER:-/usr/bin/chromedriver}"

passed=0
failed=0
mkdir -p test-output

echo "==== component tests (tests/web_ui_*.rs, wasm in headless Chromium)"
for t in tests/web_ui_*.rs; do
  [ -e "$t" ] || continue
  name=$(basename "$t" .rs)
  log="test-output/$name.log"
  cargo test --profile wasm-test --target wasm32-unknown-unknown --test "$name" 2>&1 | tee "$log"
  line=$(grep -E "^test result:" "$log" | tail -1)
  p=$(sed -nE 's/.* ([0-9]+) passed.*/\1/p' <<<"$line")
  f=$(sed -nE 's/.* ([0-9]+) failed.*/\1/p' <<<"$line")
  if [ -z "$p" ]; then
    echo "component test $name did not run (build failure?)"
    failed=$((failed + 1))
  else
    passed=$((passed + p))
    failed=$((failed + ${f:-0}))
  fi
done

echo "==== end-to-end test (trunk build --release, Playwright)"
if [ ! -d e2e/node_modules/playwright-core ]; then
  (cd e2e && npm install --no-audit --no-fund) || true
fi
if trunk build --release --offline; then
  node e2e/e2e.mjs 2>&1 | tee test-output/e2e.log
  line=$(grep -E "^[0-9]+ passed, [0-9]+ failed$" test-output/e2e.log | tail -1)
  p=$(sed -nE 's/^([0-9]+) passed.*/\1/p' <<<"$line")
  f=$(sed -nE 's/.* ([0-9]+) failed$/\1/p' <<<"$line")
  if [ -z "$p" ]; then
    failed=$((failed + 1))
  else
    passed=$((passed + p))
    failed=$((failed + f))
  fi
else
  echo "trunk build --release failed"
  failed=$((failed + 1))
fi

echo "${passed} passed, ${failed} failed"
[ "$failed" -eq 0 ]
