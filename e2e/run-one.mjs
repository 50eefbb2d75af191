// Runs one area's end-to-end checks alone (for working on them): `node e2e/run-one.mjs position`
// (calibrate, app, thesis, position, state or board) against the `trunk build --release` output in DIST (default ../dist).
// The full suite (e2e.mjs) is what the tests run.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { tally, check, assert, waitFor, openSuite } from './harness.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const DIST = path.resolve(process.env.DIST || path.join(here, '..', 'dist'));
const OUT = path.resolve(process.env.OUT || path.join(here, '..', 'test-output', 'screenshots'));
const TMP = path.resolve(path.join(OUT, '..', 'e2e-files'));
const area = process.argv[2] || 'position';
const modules = {
  calibrate: ['./checks-calibrate.mjs', 'runCalibrateChecks'],
  app: ['./checks-app.mjs', 'runAppChecks'],
  thesis: ['./checks-thesis.mjs', 'runThesisChecks'],
  position: ['./checks-position.mjs', 'runPositionChecks'],
  state: ['./checks-state.mjs', 'runStateChecks'],
  board: ['./checks-board.mjs', 'runBoardChecks'],
};
if (!modules[area]) {
  console.log(`unknown area '${area}': use one of ${Object.keys(modules).join(', ')}`);
  process.exit(2);
}

fs.mkdirSync(OUT, { recursive: true });
fs.mkdirSync(TMP, { recursive: true });
const { server, browser, context, page, pageErrors, shot } = await openSuite(DIST, OUT);
try {
  const [file, fn] = modules[area];
  const mod = await import(file);
  await mod[fn]({ check, assert, waitFor, browser, context, page, shot, OUT, TMP, DIST, server, pageErrors });
  await check('no uncaught error in the page', async () => {
    assert(pageErrors.length === 0, pageErrors.slice(0, 3).join(' | '));
  });
} finally {
  await browser.close();
  server.close();
}
console.log(`${tally.passed} passed, ${tally.failed} failed`);
process.exit(tally.failed ? 1 : 0);
