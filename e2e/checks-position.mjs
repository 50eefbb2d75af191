// End-to-end checks of the Position screen (issue 12 item 1): the mounting is chosen from the recording
// (a foot-mounted walk file is tracked as a walk, not as a board pushed on a table), the choice is said in a
// sentence, and the user can override it. Before a track exists the screen shows no empty plot frames; the
// "hold heading to the building's corridors" tick (heuristic drift elimination) reaches the track, and so does
// the magnetometer tick, whose confirmed north lets the track be drawn north-up (issue 19 item 2).
// Called by e2e.mjs with its harness: { check, assert, waitFor, browser, context, page, shot, OUT, TMP, DIST, server, pageErrors }.
// Runs on a page of its own.

import { openPage, fitsPhone } from './harness.mjs';
import fs from 'node:fs';
import zlib from 'node:zlib';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const WALK = path.join(here, '..', 'tests', 'fixtures', 'xio-gait', 'short_walk.csv');
// A PyShoe Vicon trial: its file carries the foot's Vicon track (ground truth); PyShoe's own per-trial best
// on it is 0.029 m (tests/fixtures/pyshoe-vicon/trials.json, threshold tuned on this trial's truth).
const TRIAL = path.join(here, '..', 'tests', 'fixtures', 'pyshoe-vicon', '2017-11-22-11-48-35.csv');
const PYSHOE_BEST_M = 0.029;
// x-io's corridor walk: one straight stretch there and back, where drift elimination takes building-axis updates.
const LINE = path.join(here, '..', 'tests', 'fixtures', 'xio-gait', 'straightLine_CalInertialAndMag.csv');
// x-io's corridor and stairs walk: its magnetometer (calibrated by x-io) is clean at the start and at a later
// stance, so the track gets a confirmed magnetic north (the native test gives its bearing, 305 deg).
const CORRIDOR = path.join(here, '..', 'tests', 'fixtures', 'xio-gait', 'stairsAndCorridor_CalInertialAndMag.csv');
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

  // Imports a fixture file on Live and opens Position with the ZUPT filter, foot-mounted.
  const importWalk = async (file, name) => {
    await page.click('#tab-live');
    await page.selectOption('#source-kind', 'file');
    await page.setInputFiles('#recording-import', file);
    await waitFor(async () => (await page.locator('#source-name').innerText()).includes(`file: ${name}`),
      20000, `${name} imported`);
    await page.click('#tab-position');
    await page.selectOption('#position-method', 'zupt');
    await page.selectOption('#position-mode', 'foot');
  };
  // Tracks and returns the summary line once it differs from what was shown before.
  const trackLine = async () => {
    const before = await page.locator('#position-summary-line').innerText().catch(() => '');
    await page.click('#position-compute');
    return waitFor(async () => {
      if (await page.locator('#position-progress').count()) return '';
      const l = await page.locator('#position-summary-line').innerText().catch(() => '');
      return l && l !== before ? l : '';
    }, 60000, 'the walk tracked');
  };

  await check('Position 11: before Compute no empty plot frame is shown, one sentence says where the plots come; the heading-hold tick is off, labelled, keyboard-operable and fits 390 px', async () => {
    await page.click('#tab-position');
    await page.waitForSelector('#position-compute', { timeout: 10000 });
    const frames = await page.locator('.screen.position canvas, .screen.position figure.plot').count();
    assert(frames === 0, `${frames} plot canvases or frames before any track`);
    const hint = await page.locator('#position-placeholder').innerText();
    assert(/Press Compute/.test(hint) && /plots appear here/.test(hint), hint);
    const box = page.locator('#position-hold-heading');
    assert(!(await box.isChecked()), 'the heading hold is on by default');
    // Its name comes from its <label for>, its help from aria-describedby.
    const byLabel = page.getByLabel("Hold heading to the building's corridors (heuristic drift elimination)");
    assert((await byLabel.count()) === 1 && (await byLabel.getAttribute('id')) === 'position-hold-heading', 'the label does not name the tick');
    const help = await page.locator(`#${await box.getAttribute('aria-describedby')}`).innerText();
    assert(/within 10 deg of a building axis/.test(help) && /bends any walk that is not along corridors/.test(help), help);
    // By keyboard: the Space key ticks and unticks it.
    await box.focus();
    await page.keyboard.press('Space');
    assert(await box.isChecked(), 'Space did not tick it');
    await page.keyboard.press('Space');
    assert(!(await box.isChecked()), 'Space did not untick it');
    const phone = await fitsPhone(page, '.screen.position .hold-heading');
    assert(phone.ok, `at 390 px: ${JSON.stringify(phone.fit)}`);
    return `no plot frame before Compute ("${hint}"); tick off, labelled, Space toggles, fits 390 px (${JSON.stringify(phone.fit)})`;
  });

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
    // ... and loses nothing: the track already shown stays, said to be the earlier one.
    const kept = await page.locator('#position-error').innerText();
    assert(/computed before/.test(kept), kept);
    assert((await page.locator('#position-path').count()) === 1, 'the path plot went with the failed Compute');
    assert((await stancesOf()) === 1, `kept: ${await page.locator('#position-summary-line').innerText().catch(() => 'no summary')}`);
    await page.fill('#position-threshold', '');
    await page.locator('#position-threshold').dispatchEvent('change');
    await compute('auto');
    assert((await stancesOf()) === autoStances, `auto again: ${await stancesOf()} vs ${autoStances}`);
    return `${auto}; ${autoStances} stances; override -> 1 stance; a bad number keeps that track`;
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

  await check("Position 11: ticked, the heading hold takes building-axis heading updates on x-io's corridor walk (and the plots come with the track); unticked, the summary says nothing of it; the tick stays across tabs", async () => {
    await importWalk(LINE, 'straightLine_CalInertialAndMag.csv');
    await page.check('#position-hold-heading');
    // Away and back: the tick is kept, as the method, mounting and threshold are.
    await page.click('#tab-library');
    await page.click('#tab-position');
    assert(await page.locator('#position-hold-heading').isChecked(), 'the tick went on a tab change');
    const held = await trackLine();
    const updates = num(held.match(/(\d+) building-axis heading updates \(heuristic drift elimination;/)?.[1]);
    assert(updates > 0, `held: ${held.slice(-300)}`);
    assert(/heading: held to the first straight stretch's axes/.test(held), held.slice(-200));
    await page.waitForTimeout(300);
    const plots = await page.locator('.screen.position canvas').evaluateAll((c) => c.map((x) => x.id));
    assert(['position-xyz', 'position-path', 'position-velocity'].every((id) => plots.includes(id)), `plots after the track: ${plots}`);
    await page.uncheck('#position-hold-heading');
    const free = await trackLine();
    assert(!/building-axis|heuristic drift elimination/.test(free), `unticked: ${free.slice(-300)}`);
    // The thesis pipeline has no heading filter to hold: the tick is not offered there.
    await page.selectOption('#position-method', 'thesis');
    assert(await page.locator('#position-hold-heading').isDisabled(), 'the tick is offered for the thesis pipeline');
    await page.selectOption('#position-method', 'zupt');
    await page.selectOption('#position-mode', 'auto');
    return `ticked: ${held.match(/\d+ building-axis heading updates \([^)]*\)/)[0]}; unticked: none said; plots ${plots.join(', ')}`;
  });

  await check("Position 12: the magnetometer tick (off without a calibration, keyboard-operable) reaches the track of x-io's corridor walk, whose summary gives magnetic north; north-up then turns the plots (east / north axes, the end point turned by 90 deg minus the bearing, its distance kept) and is refused with a reason where north is unknown; fits 390 px", async () => {
    await importWalk(CORRIDOR, 'stairsAndCorridor_CalInertialAndMag.csv');
    const mag = page.locator('#position-magnetometer');
    const up = page.locator('#position-north-up');
    assert(!(await mag.isDisabled()), 'the magnetometer tick is not offered for a recording with a magnetometer');
    assert(!(await mag.isChecked()), 'the magnetometer is on without a calibration');
    const byLabel = page.getByLabel('Heading from the magnetometer where its field is clean');
    assert((await byLabel.count()) === 1 && (await byLabel.getAttribute('id')) === 'position-magnetometer', 'the label does not name the tick');
    const help = await page.locator(`#${await mag.getAttribute('aria-describedby')}`).innerText();
    assert(/norm within 3 %/.test(help) && /calibrated/.test(help), help);
    const plain = await trackLine();
    assert(/0 magnetometer heading updates/.test(plain) && !/magnetic north/.test(plain), plain.slice(-300));
    assert(await up.isDisabled(), 'north-up offered for a track without the magnetometer');
    const whyNot = await page.locator('#position-north-up-help').innerText();
    assert(/did not use the magnetometer/.test(whyNot), whyNot);
    const endOf = async () => {
      const cells = await page.locator('#position-summary td').allInnerTexts();
      const i = cells.findIndex((c) => c.startsWith('end position'));
      return { label: cells[i], xyz: cells[i + 1].split(',').map((v) => Number(v.replace(/[^\d.-]/g, ''))) };
    };
    // By keyboard: Space ticks the magnetometer on.
    await mag.focus();
    await page.keyboard.press('Space');
    assert(await mag.isChecked(), 'Space did not tick the magnetometer');
    const withMag = await trackLine();
    const taken = num(withMag.match(/(\d+) magnetometer heading updates/)?.[1]);
    const bearing = num(withMag.match(/points at a bearing of (\d+) deg/)?.[1]);
    assert(taken > 0 && Number.isFinite(bearing), withMag.slice(-400));
    assert(/later stances? agreed with it/.test(withMag), withMag.slice(-300));
    assert(!(await up.isDisabled()), 'north-up not offered for a track with a confirmed north');
    const own = await endOf();
    await up.focus();
    await page.keyboard.press('Space');
    assert(await up.isChecked(), 'Space did not tick north-up');
    await page.waitForTimeout(400);
    const turned = await endOf();
    assert(turned.label === 'end position east, north, up', turned.label);
    const [a, b] = [own.xyz, turned.xyz];
    const dist = (p) => Math.hypot(p[0], p[1]);
    assert(Math.abs(dist(a) - dist(b)) < 0.01 && Math.abs(a[2] - b[2]) < 0.002, `end ${a} -> ${b}`);
    const turn = (Math.atan2(b[1], b[0]) - Math.atan2(a[1], a[0])) * 180 / Math.PI;
    const off = ((turn - (90 - bearing)) % 360 + 540) % 360 - 180;
    assert(Math.abs(off) < 1, `turned ${turn.toFixed(1)} deg, expected ${90 - bearing}`);
    const pathLabel = await page.locator('#position-path').getAttribute('aria-label');
    assert(/north up/.test(pathLabel), pathLabel.slice(0, 200));
    const xyzLabel = await page.locator('#position-xyz').getAttribute('aria-label');
    assert(/east/.test(xyzLabel) && /north/.test(xyzLabel), xyzLabel.slice(0, 200));
    const phone = await fitsPhone(page, '.screen.position .hold-heading');
    assert(phone.ok, `at 390 px: ${JSON.stringify(phone.fit)}`);

    // The straight line's start field is disturbed (no later stance agrees): north-up is refused, saying why.
    await importWalk(LINE, 'straightLine_CalInertialAndMag.csv');
    assert(await mag.isChecked(), 'the magnetometer tick did not stay');
    const line = await trackLine();
    assert(/magnetic north unknown/.test(line), line.slice(-300));
    assert(await up.isDisabled(), 'north-up offered where north is unknown');
    const refused = await page.locator('#position-north-up-help').innerText();
    assert(/cannot be drawn north-up/.test(refused), refused);
    const lineEnd = await endOf();
    assert(lineEnd.label === 'end position x, y, z', `north-up drawn without a north: ${lineEnd.label}`);
    await page.uncheck('#position-north-up').catch(() => {});
    await mag.focus();
    await page.keyboard.press('Space');
    assert(!(await mag.isChecked()), 'Space did not untick the magnetometer');
    return `${taken} heading updates, x axis at bearing ${bearing} deg; end ${a.join(', ')} -> ${b.join(', ')} (turned ${turn.toFixed(1)} deg); straight line: "${refused.slice(0, 120)}"`;
  });
  await check('Position 13: a corrupted file (a reading of 1e300) ends in a sentence that says what it reads and what to check, not a track of NaN', async () => {
    const { TMP } = h;
    const rows = ['t_s,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z'];
    for (let k = 0; k < 1000; k++) rows.push(`${(k * 0.005).toFixed(3)},${k === 600 ? '1e300' : '0'},0,9.80665,0,0,0`);
    const file = path.join(TMP, 'corrupted.csv');
    fs.writeFileSync(file, rows.join('\n') + '\n');
    const errorsBefore = pageErrors.length;
    await importWalk(file, 'corrupted.csv');
    await page.click('#position-compute');
    const text = await waitFor(async () => {
      if (await page.locator('#position-progress').count()) return '';
      return (await page.locator('#position-error').count()) ? page.locator('#position-error').innerText() : '';
    }, 60000, 'the corrupted file refused');
    assert(/became infinite or undefined/.test(text) && /up to 1\.000e300 m\/s\^2/.test(text)
      && /most extreme reading at 3\.00 s/.test(text) && /check the file's units/.test(text), text);
    const summary = await page.locator('#position-summary-line').innerText().catch(() => '');
    assert(!/NaN/.test(summary), `a NaN summary is shown: ${summary}`);
    assert(pageErrors.length === errorsBefore, `page errors: ${pageErrors.slice(errorsBefore).join('; ')}`);
    return text.slice(0, 160);
  });
  await check('Position 14: a PyShoe trial whose gyro clips (x at about -9.6 rad/s): the summary names the ceiling, and the track scores under PyShoe\'s own best on it', async () => {
    const { TMP } = h;
    // The fixture is stored gzip-compressed; the page imports the CSV a user would have.
    const gz = path.join(here, '..', 'tests', 'fixtures', 'pyshoe-vicon', '2017-11-27-11-13-10.csv.gz');
    const file = path.join(TMP, '2017-11-27-11-13-10.csv');
    fs.writeFileSync(file, zlib.gunzipSync(fs.readFileSync(gz)));
    await importWalk(file, '2017-11-27-11-13-10.csv');
    const line = await trackLine();
    const m = line.match(/gyro on a ceiling it hits stride after stride \(x <= -(9\.\d+) rad\/s: (\d+) samples\)/);
    assert(m && Number(m[2]) >= 16, line);
    await waitFor(async () => (await page.locator('#position-truth').count()) > 0, 10000, 'the truth line');
    const truth = await page.locator('#position-truth').innerText();
    const armse = Number((truth.match(/PyShoe's ARMSE[^)]*\) ([0-9.]+) m/) || [])[1]);
    // PyShoe's per-trial best on this trial is 0.094 m (trials.json); without the rule ours is 0.118 m.
    assert(armse > 0 && armse < 0.094, `ARMSE ${armse} m: ${truth}`);
    return `ceiling x <= -${m[1]} rad/s (${m[2]} samples); PyShoe ARMSE ${armse} m (PyShoe's best 0.094 m)`;
  });
  await page.close();
}
