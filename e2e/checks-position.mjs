// End-to-end checks of the Position screen (issue 12 item 1): the mounting is chosen from the recording
// (a foot-mounted walk file is tracked as a walk, not as a board pushed on a table), the choice is said in a
// sentence, and the user can override it.
// Called by e2e.mjs with its harness: { check, assert, waitFor, browser, context, page, shot, OUT, TMP, DIST, server, pageErrors }.
// Runs on a page of its own.

import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const WALK = path.join(here, '..', 'tests', 'fixtures', 'xio-gait', 'short_walk.csv');
const num = (text) => Number((String(text).match(/-?\d+(\.\d+)?/) || [NaN])[0]);

export async function runPositionChecks(h) {
  const { check, assert, waitFor, context, server, pageErrors } = h;
  const page = await context.newPage();
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => {
    if (m.type() === 'error' && !/^Failed to load resource/.test(m.text())) pageErrors.push(m.text());
  });
  await page.goto(server.url, { waitUntil: 'load' });
  await page.waitForSelector('#source-kind', { timeout: 30000 });

  // Tracks the current recording with the mounting `mode` and returns the summary's figures.
  const compute = async (mode) => {
    await page.selectOption('#position-mode', mode);
    const before = (await page.locator('#position-mode-reason').count())
      ? await page.locator('#position-mode-reason').innerText() : '';
    await page.click('#position-compute');
    await waitFor(async () => {
      if (await page.locator('#position-progress').count()) return false;
      if (!(await page.locator('#position-summary').count())) return false;
      const r = await page.locator('#position-mode-reason').innerText();
      return r !== before || mode === 'auto';
    }, 60000, `track with mounting ${mode}`);
    await page.waitForTimeout(300);
    const cells = await page.locator('#position-summary td').allInnerTexts();
    const at = (label) => num(cells[cells.indexOf(label) + 1]);
    return {
      reason: await page.locator('#position-mode-reason').innerText(),
      distance: at('distance travelled'),
      gap: at('end to start'),
    };
  };

  let auto;
  await check('Position 1: a foot-mounted walk file is tracked as foot-mounted by default, and says why', async () => {
    await page.selectOption('#source-kind', 'file');
    await page.setInputFiles('#recording-import', WALK);
    await page.click('#tab-position');
    await page.waitForSelector('#position-mode', { timeout: 10000 });
    await waitFor(async () => num((await page.locator('.screen.position .toolbar').innerText()).match(/recording: (\d+)/)?.[1]) > 1000,
      20000, 'the walk imported');
    assert(await page.locator('#position-mode').inputValue() === 'auto', 'the mounting does not default to auto');
    auto = await compute('auto');
    assert(/^auto: foot-mounted: .*repeats every [0-9.]+ s/.test(auto.reason), auto.reason);
    assert(Number.isFinite(auto.distance) && Number.isFinite(auto.gap), JSON.stringify(auto));
    return `${auto.reason}; distance ${auto.distance} m, end gap ${auto.gap} m`;
  });

  await check('Position 1: the user can override the mounting (hand on a table) and the result changes', async () => {
    const hand = await compute('hand');
    assert(/chosen by the user/.test(hand.reason), hand.reason);
    assert(hand.distance !== auto.distance || hand.gap !== auto.gap, `same result: ${JSON.stringify(hand)}`);
    const foot = await compute('foot');
    // Forcing foot-mounted gives what auto chose for this walk.
    assert(Math.abs(foot.distance - auto.distance) < 1e-3 && Math.abs(foot.gap - auto.gap) < 1e-3,
      `foot ${JSON.stringify(foot)} vs auto ${JSON.stringify(auto)}`);
    await page.selectOption('#position-mode', 'auto');
    return `hand on a table: distance ${hand.distance} m, end gap ${hand.gap} m; foot: ${foot.distance} m, ${foot.gap} m`;
  });
  await page.close();
}
