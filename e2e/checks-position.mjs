// End-to-end checks of the Position screen (issue 12 item 1): the mounting is chosen from the recording
// (a foot-mounted walk file is tracked as a walk, not as a board pushed on a table), the choice is said in a
// sentence, and the user can override it.
// Called by e2e.mjs with its harness: { check, assert, waitFor, browser, context, page, shot, OUT, TMP, DIST, server, pageErrors }.
// Runs on a page of its own.

import { openPage } from './harness.mjs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const WALK = path.join(here, '..', 'tests', 'fixtures', 'xio-gait', 'short_walk.csv');
// A PyShoe Vicon trial: its file carries the foot's Vicon track (ground truth); PyShoe's own per-trial best
// on it is 0.029 m (tests/fixtures/pyshoe-vicon/trials.json, threshold tuned on this trial's truth).
const TRIAL = path.join(here, '..', 'tests', 'fixtures', 'pyshoe-vicon', '2017-11-22-11-48-35.csv');
const PYSHOE_BEST_M = 0.029;
const num = (text) => Number((String(text).match(/-?\d+(\.\d+)?/) || [NaN])[0]);

export async function runPositionChecks(h) {
  const { check, assert, waitFor, context, server, pageErrors } = h;
  const page = await openPage(h, '', '#source-kind');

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

  await check('Position 10: the chosen stance threshold is shown with its reason, and an override is used and said', async () => {
    await compute('auto');
    const auto = await page.locator('#position-threshold-reason').innerText();
    assert(/^stance threshold: threshold [0-9.]+e[0-9]+/.test(auto) && !/override/.test(auto), auto);
    const stancesOf = async () => num((await page.locator('#position-summary-line').innerText()).match(/(\d+) stances once/)?.[1]);
    const autoStances = await stancesOf();
    // A threshold above every value of the statistic: the whole walk is one stance.
    await page.fill('#position-threshold', '1e12');
    await page.locator('#position-threshold').dispatchEvent('change');
    await page.click('#position-compute');
    await waitFor(async () => /override/.test(await page.locator('#position-threshold-reason').innerText().catch(() => '')),
      60000, 'the override reason');
    const forced = await page.locator('#position-threshold-reason').innerText();
    assert(/1\.000e12 given by the user \(override\)/.test(forced), forced);
    assert((await stancesOf()) === 1, `override: ${await page.locator('#position-summary-line').innerText()}`);
    // A bad number is refused with a sentence; an empty box goes back to the recording's choice.
    await page.fill('#position-threshold', 'abc');
    await page.locator('#position-threshold').dispatchEvent('change');
    await page.click('#position-compute');
    await waitFor(async () => /not a positive number/.test(await page.locator('.screen.position [role=alert]').innerText().catch(() => '')),
      10000, 'the bad threshold sentence');
    await page.fill('#position-threshold', '');
    await page.locator('#position-threshold').dispatchEvent('change');
    await compute('auto');
    assert((await stancesOf()) === autoStances, `auto again: ${await stancesOf()} vs ${autoStances}`);
    return `${auto}; ${autoStances} stances; override -> 1 stance`;
  });

  await check('Position 1: a PyShoe trial file shows its Vicon truth on the path plot, scored as PyShoe scores', async () => {
    await page.click('#tab-live');
    await page.selectOption('#source-kind', 'file');
    await page.setInputFiles('#recording-import', TRIAL);
    await page.click('#tab-position');
    await waitFor(async () => /recording: 4\d{3} samples/.test(await page.locator('.screen.position .toolbar').innerText()),
      20000, 'the trial imported');
    await compute('auto');
    await waitFor(async () => (await page.locator('#position-truth').count()) > 0, 10000, 'the truth line');
    const line = await page.locator('#position-truth').innerText();
    const m = line.match(/PyShoe's ARMSE \(its one-point alignment 0\.8 m from the start, 2-D\) ([0-9.]+) m; least-squares alignment \(kinder, every sample\) ([0-9.]+) m/);
    assert(m, line);
    const [armse, ls] = [Number(m[1]), Number(m[2])];
    assert(armse > 0 && armse <= 1.2 * PYSHOE_BEST_M, `PyShoe ARMSE ${armse} m vs PyShoe's best ${PYSHOE_BEST_M} m`);
    assert(ls > 0 && ls < 0.1, `least squares ${ls} m`);
    const alt = await page.locator('#position-path canvas, canvas#position-path').first().getAttribute('aria-label');
    assert(/aligned to the PyShoe Vicon truth/.test(alt) && /ground truth: \d+ points/.test(alt), alt);
    // The detected stances (footprints) are marked on the path, one per stance the summary counts.
    const stances = num((await page.locator('#position-summary-line').innerText()).match(/(\d+) stances once/)?.[1]);
    assert(new RegExp(`stances \\(${stances}\\): ${stances} marked`).test(alt), `${stances} stances; alt: ${alt.slice(-80)}`);
    // An x-io walk carries no truth: the line goes.
    await page.click('#tab-live');
    await page.setInputFiles('#recording-import', WALK);
    await page.click('#tab-position');
    await waitFor(async () => /recording: [0-9]{4,} samples/.test(await page.locator('.screen.position .toolbar').innerText())
      && !/recording: 4\d{3} samples/.test(await page.locator('.screen.position .toolbar').innerText()), 20000, 'the walk imported');
    await compute('auto');
    await waitFor(async () => (await page.locator('#position-truth').count()) === 0
      && (await page.locator('#position-summary').count()) > 0, 60000, 'no truth line for a file without truth');
    return `${line.slice(0, 160)}`;
  });
  await page.close();
}
