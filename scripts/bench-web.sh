#!/usr/bin/env bash
# Web UI benchmark: main-thread frame time of the Live screen with the simulated board streaming at 1 kHz and all
# plots visible (Playwright + performance.now() in requestAnimationFrame, 10 s; goal p95 < 8 ms), the main-thread
# cost of handing a 20k-sample track job to the worker and reading its result (e2e/post-bench.mjs), and the sizes
# of the release wasm (app and worker). Prints tables. Builds dist/ with `trunk build --release` unless
# --no-build is given. Assumes scripts/setup.sh --all has run.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
if [ "${1:-}" != "--no-build" ]; then
  trunk build --release --offline
fi
[ -d e2e/node_modules/playwright-core ] || (cd e2e && npm install --no-audit --no-fund)
node e2e/bench.mjs
echo
node e2e/post-bench.mjs
echo
echo "| release wasm | bytes | gzip bytes |"
echo "|---|---:|---:|"
for w in dist/*.wasm; do
  printf '| %s | %s | %s |\n' "$(basename "$w")" "$(stat -c %s "$w")" "$(gzip -9c "$w" | wc -c)"
done
