// End-to-end checks of issue 18's "state that never lies" and "a calibration applied only where it belongs"
// (items 1, 2, 4, 6, 8, 11): Position and Thesis keep settings, results and running jobs across tab changes;
// a simulated-board calibration is not applied to an x-io or PyShoe file (they track exactly as raw, and the
// page says why), ticking it on is possible and labelled; Record asks before replacing an unexported
// recording; Export says source, rate and calibration in comment lines; the Library shows the calibration's
// own date, readable quality figures and a "none (raw data)" choice; tabs are tabs, with a skip link; Enter
// saves a rename; an arrow key on the motion selector does not end a recording; a file's notices go when the
// next file loads; an About panel with the version and the board.
// Called by e2e.mjs / run-one.mjs with the harness: { check, assert, waitFor, context, server, pageErrors, OUT, TMP }.

import { openPage, fitsPhone } from './harness.mjs';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const WALK = path.join(here, '..', 'tests', 'fixtures', 'xio-gait', 'short_walk.csv');
const TRIAL = path.join(here, '..', 'tests', 'fixtures', 'pyshoe-vicon', '2017-11-22-11-48-35.csv');
const IMUCAL = path.join(here, '..', 'tests', 'fixtures', 'imucal', 'annotated_session.csv');
const num = (text) => Number((String(text).match(/-?\d+(\.\d+)?/) || [NaN])[0]);
const SIM_BOARD = "simulated board (thesis's sensor errors, 6.3)";

// A calibration of the simulated board with the thesis's distortions, dated 2026-11-03 10:20 UTC: applied to
// another board's data it would bend the track (accelerometer scale 5 % off, gyro biases of 1 deg/s).
function simCalibration() {
  const meta = (extra) => ({ method: 'improved: test', samples: 1000, passes: 1, date: '2026-11-03T10:20:00Z', notes: '', ...extra });
  return JSON.stringify({
    version: 1,
    name: 'sim desk',
    board: SIM_BOARD,
    accelerometer: { T: [[1.05, 0, 0], [0, 0.95, 0], [0, 0, 1.02]], bias: [0.3, -0.2, 0.4], unit: 'm/s^2',
      ...meta({ quality: { residual_rms_mps2: 0.012, poses: 12 } }) },
    gyrometer: { T: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], bias: [0.02, -0.015, 0.018], unit: 'rad/s',
      ...meta({ quality: { residual_rms_unit: 0.004, mag_lag_ms: 7.5, mag_lag_explained: 0.885 } }) },
    magnetometer: { T: [[1.2, 0, 0], [0, 0.9, 0], [0, 0, 1.1]], bias: [10, -5, 20], unit: 'uT',
      ...meta({ quality: { spread_pct: 0.81, gaps_pct: 3.0, wobble_pct: 1.2, fit_error_pct: 0.5, noise_ut: 0.4 } }) },
  }, null, 2);
}

export async function runStateChecks(h) {
  const { check, assert, waitFor, context, server, pageErrors, TMP } = h;
  const page = await openPage(h, '', '#source-kind');

  const importFile = async (file, samples) => {
    await page.click('#tab-live');
    await page.selectOption('#source-kind', 'file');
    await page.setInputFiles('#recording-import', file);
    await waitFor(async () => new RegExp(`file: ${path.basename(file)}`).test(await page.locator('#source-name').innerText()),
      20000, `${path.basename(file)} imported`);
  };
  // Computes on the Position screen and returns the summary's figures and the words beside them.
  const compute = async () => {
    const before = (await page.locator('#position-computed').count()) ? await page.locator('#position-summary-line').innerText() : '';
    await page.click('#position-compute');
    await page.waitForTimeout(300);
    await waitFor(async () => !(await page.locator('#position-progress').count())
      && (await page.locator('#position-summary').count()) > 0, 90000, 'the track');
    const cells = await page.locator('#position-summary td').allInnerTexts();
    const at = (label) => num(cells[cells.indexOf(label) + 1]);
    return {
      distance: at('distance travelled'), gap: at('end to start'),
      computed: await page.locator('#position-computed').innerText(),
      line: await page.locator('#position-summary-line').innerText(), before,
    };
  };

  await check('State 1: Position keeps method, mounting, threshold and result across tab changes and a click on its own tab; the shown method runs', async () => {
    await importFile(WALK);
    await page.click('#tab-position');
    await page.selectOption('#position-method', 'thesis');
    await page.selectOption('#position-mode', 'foot');
    await page.fill('#position-threshold', '3e5');
    await page.locator('#position-threshold').dispatchEvent('change');
    const first = await compute();
    assert(/thesis pipeline/.test(first.computed), first.computed);
    const summary = await page.locator('#position-summary').innerText();
    // A click on the Position tab itself changes nothing.
    await page.click('#tab-position');
    await page.waitForTimeout(300);
    assert((await page.locator('#position-summary').count()) === 1, 'the result went on a click of its own tab');
    assert(await page.locator('#position-method').inputValue() === 'thesis', 'method reset on its own tab');
    // Away and back: settings and result are there.
    await page.click('#tab-library');
    await page.click('#tab-position');
    await page.waitForSelector('#position-method', { timeout: 5000 });
    const got = {
      method: await page.locator('#position-method').inputValue(),
      mode: await page.locator('#position-mode').inputValue(),
      threshold: await page.locator('#position-threshold').inputValue(),
    };
    assert(got.method === 'thesis' && got.mode === 'foot' && got.threshold === '3e5', JSON.stringify(got));
    assert((await page.locator('#position-summary').innerText()) === summary, 'the result changed after a tab change');
    // Compute again: the method shown (thesis) is the one that runs.
    const again = await compute();
    assert(/thesis pipeline/.test(again.computed) && Math.abs(again.gap - first.gap) < 1e-3, `${again.computed}; ${again.gap} vs ${first.gap}`);
    // A track left running on another tab finishes there.
    await page.selectOption('#position-method', 'zupt');
    await page.fill('#position-threshold', '');
    await page.locator('#position-threshold').dispatchEvent('change');
    await page.selectOption('#position-mode', 'auto');
    await page.click('#position-compute');
    await page.click('#tab-live');
    await page.waitForTimeout(4000);
    await page.click('#tab-position');
    await waitFor(async () => /ZUPT filter/.test(await page.locator('#position-computed').innerText().catch(() => ''))
      && !(await page.locator('#position-progress').count()), 60000, 'the track run while away');
    return `thesis pipeline kept, end gap ${first.gap} m; ZUPT run while on Live finished`;
  });

  let rawGap;
  await check('State 2: a simulated-board calibration is not applied to an x-io walk (tracks exactly as raw, says why); ticked on, it is applied and labelled', async () => {
    // Raw first, no calibration selected.
    await page.click('#tab-position');
    const raw = await compute();
    rawGap = raw.gap;
    // x-io's point samples read as such (the file's declared gyro convention): 21 mm; as interval means 40 mm.
    assert(Math.abs(raw.gap - 0.021) <= 0.0015, `raw end gap ${raw.gap} m (README: 21 mm as declared, 40 mm as interval means)`);
    assert(/data raw/.test(raw.computed), raw.computed);
    // Import the simulated-board calibration and select it.
    const file = path.join(TMP, 'sim-desk.json');
    fs.writeFileSync(file, simCalibration());
    await page.click('#tab-library');
    await page.setInputFiles('#library-import', file);
    const row = page.locator('.library-row[data-name="sim desk"]').first();
    await row.waitFor({ timeout: 10000 });
    await row.locator('input[type=radio]').check();
    await waitFor(async () => row.locator('input[type=radio]').isChecked(), 5000, 'the calibration selected');
    await page.click('#tab-position');
    const notApplied = await page.locator('#position-calibration').innerText();
    assert(/was not applied/.test(notApplied) && /x-io NGIMU file/.test(notApplied) && /simulated board/.test(notApplied), notApplied);
    const kept = await compute();
    assert(kept.gap === raw.gap && kept.distance === raw.distance, `with the calibration selected: ${kept.gap} m vs raw ${raw.gap} m`);
    assert(/data raw/.test(kept.computed), kept.computed);
    // Ticked on: applied, and the result says with which calibration.
    await page.check('#position-apply-cal');
    const forced = await compute();
    assert(/calibrated with sim desk \(2026-11-03 10:20 UTC\)/.test(forced.computed), forced.computed);
    assert(Math.abs(forced.gap - raw.gap) > 0.01, `ticked on, the track did not change: ${forced.gap} m`);
    assert(/ticked it on/.test(await page.locator('#position-calibration').innerText()), 'no word that it was ticked on');
    return `raw ${raw.gap} m; selected but not applied ${kept.gap} m ("${notApplied.slice(0, 90)}..."); ticked on ${forced.gap} m`;
  });

  await check('State 3 (issue 18 item 3): with an accelerometer-first whole-board calibration applied, Position says the body frame\'s heading is a gauge (not for a per-sensor set); it wraps at 390 px', async () => {
    // The x-io walk with "sim desk" (per-sensor methods) ticked on: no word on the body frame.
    await page.click('#tab-position');
    assert(await page.locator('#position-apply-cal').isChecked(), 'sim desk not ticked on');
    assert(!(await page.locator('#position-heading-gauge').count()), 'a per-sensor set said the accelerometer-first frame');
    // A whole-board set: gyrometer fitted to the gravity directions between the poses (calibrate_all's accel-first order).
    const whole = JSON.parse(simCalibration());
    whole.name = 'sim whole board';
    whole.gyrometer.method = 'improved: gravity directions between still poses (imu_tk-like), Levenberg-Marquardt; bias from the poses';
    const file = path.join(TMP, 'sim-whole.json');
    fs.writeFileSync(file, JSON.stringify(whole, null, 2));
    await page.click('#tab-library');
    await page.setInputFiles('#library-import', file);
    const pick = async (name) => {
      const row = page.locator(`.library-row[data-name="${name}"]`).first();
      await row.waitFor({ timeout: 10000 });
      await row.locator('input[type=radio]').check();
      await waitFor(async () => row.locator('input[type=radio]').isChecked(), 5000, `${name} selected`);
    };
    await pick('sim whole board');
    await page.click('#tab-position');
    // Another calibration: the tick is asked again (x-io file), so tick it on.
    if (!(await page.locator('#position-apply-cal').isChecked())) await page.check('#position-apply-cal');
    const note = await page.locator('#position-heading-gauge').innerText({ timeout: 3000 });
    assert(/accelerometer-first/.test(note) && /heading/.test(note) && /gauge/.test(note) && /0\.30 %/.test(note) && /8\.4 deg/.test(note), note);
    // Unticked (raw data): no note.
    await page.uncheck('#position-apply-cal');
    assert(!(await page.locator('#position-heading-gauge').count()), 'the note stayed on raw data');
    await page.check('#position-apply-cal');
    const phone = await fitsPhone(page, '#position-heading-gauge');
    assert(phone.ok, `at 390 px: ${JSON.stringify(phone.fit)}`);
    // Back to "sim desk" for the checks that follow.
    await page.click('#tab-library');
    await pick('sim desk');
    await page.click('#tab-position');
    return `"${note}"; 390 px: ${Math.round(phone.fit.height)} px tall, within ${phone.fit.inner} px`;
  });

  await check('State 2: a PyShoe trial with the simulated-board calibration selected scores as raw (PyShoe ARMSE 0.031 m) and says why', async () => {
    await importFile(TRIAL);
    await page.click('#tab-position');
    // The choice made for the x-io file is forgotten with the new file.
    assert(!(await page.locator('#position-apply-cal').isChecked()), 'the tick carried over to another file');
    await compute();
    await waitFor(async () => (await page.locator('#position-truth').count()) > 0, 10000, 'the truth line');
    const line = await page.locator('#position-truth').innerText();
    const armse = Number((line.match(/PyShoe's ARMSE[^)]*\) ([0-9.]+) m/) || [])[1]);
    assert(Math.abs(armse - 0.031) <= 0.0015, `ARMSE ${armse} m: ${line}`);
    const why = await page.locator('#position-calibration').innerText();
    assert(/was not applied/.test(why) && /PyShoe trial file/.test(why), why);
    return `ARMSE ${armse} m; ${why.slice(0, 100)}`;
  });

  await check('State 2: on the simulated board the calibration applies by default and Live says "calibrated with NAME (date)"; the Library has "none (raw data)"', async () => {
    await page.click('#tab-live');
    await page.selectOption('#source-kind', 'simulated');
    await waitFor(async () => /calibrated with sim desk \(2026-11-03 10:20 UTC\)/.test(await page.locator('#live-calibration').innerText()),
      10000, 'the Live label');
    assert(await page.locator('#live-apply-cal').isChecked(), 'not ticked on its own board');
    await page.click('#tab-library');
    await page.check('#library-none');
    await page.click('#tab-live');
    const raw = await page.locator('#live-calibration').innerText();
    assert(/^raw data/.test(raw), raw);
    return raw;
  });

  await check('State 8: the Library shows the calibration\'s own date and every quality figure with a label and unit', async () => {
    await page.click('#tab-library');
    const row = page.locator('.library-row[data-name="sim desk"]').first();
    const date = await row.locator('td.date').innerText();
    assert(date === '2026-11-03 10:20 UTC', `date ${date}`);
    const q = await row.locator('.quality-list li').allInnerTexts();
    assert(q.length === 10, `${q.length} quality lines: ${q.join(' | ')}`);
    assert(q.some((l) => /magnetometer: spread of the field magnitude .* 0\.8100 %/.test(l)), q.join(' | '));
    assert(q.some((l) => /gyrometer: magnetometer lag behind the gyrometer 7\.50 ms/.test(l)), q.join(' | '));
    assert(q.some((l) => /accelerometer: rms residual of \|a\| against g 0\.0120 m\/s\^2/.test(l)), q.join(' | '));
    assert(!q.some((l) => /_pct|_ms|_ut/.test(l)), `a raw key is shown: ${q.join(' | ')}`);
    // Enter saves a rename.
    await row.locator('button', { hasText: 'Rename' }).click();
    await row.locator('input.rename').fill('sim desk renamed');
    await row.locator('input.rename').press('Enter');
    await page.locator('.library-row[data-name="sim desk renamed"]').first().waitFor({ timeout: 5000 });
    return `${date}; ${q.length} figures, e.g. "${q[0]}"`;
  });

  await check('State 6: Record asks before replacing a stopped, unexported recording; Export says source, rate and calibration', async () => {
    await page.click('#tab-live');
    await page.click('#record');
    await page.waitForTimeout(1500);
    await page.click('#record');
    const n = num((await page.locator('#recording-info').innerText()).match(/recording: (\d+)/)[1]);
    assert(n > 50, `${n} samples`);
    await page.click('#record');
    await page.waitForSelector('#record-confirm', { timeout: 3000 });
    assert(/was not exported/.test(await page.locator('#record-confirm').innerText()), 'no question');
    assert((await page.locator('#record').innerText()) === 'Record', 'it started recording anyway');
    await page.click('#record-confirm-cancel');
    const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 10000 }), page.click('#export-recording')]);
    const name = dl.suggestedFilename();
    const file = path.join(TMP, name);
    await dl.saveAs(file);
    const text = fs.readFileSync(file, 'utf8');
    const lines = text.split('\n');
    assert(/^imu-lab-simulated-board-.*-raw-\d{4}-\d{2}-\d{2}-\d{2}-\d{2}\.csv$/.test(name), name);
    assert(lines[1] === `# source: ${SIM_BOARD}`, lines[1]);
    assert(/^# rate: 200\.0 Hz/.test(lines[2]), lines[2]);
    assert(/^# calibration: raw/.test(lines[3]), lines[3]);
    const data = lines.filter((l) => l && !l.startsWith('#'));
    const t = data.slice(1, 6).map((l) => l.split(',')[0]);
    assert(t.every((x) => x.length <= 8), `t_s with float noise: ${t.join(' ')}`);
    // Exported: Record no longer asks.
    await page.click('#record');
    await page.waitForTimeout(300);
    assert(!(await page.locator('#record-confirm').count()) && (await page.locator('#record').innerText()) === 'Stop', 'asked after export');
    await page.click('#record');
    return `${name}; ${lines.slice(1, 4).join(' | ')}; t_s ${t.join(', ')}`;
  });

  await check('State 11: tabs with tab roles and a skip link; an arrow key on the motion selector does not end a recording; a file\'s notices go with the next file; About shows the version and board', async () => {
    const roles = await page.locator('[role=tab]').count();
    const selected = await page.locator('[role=tab][aria-selected=true]').allInnerTexts();
    assert(roles === 5 && selected.length === 1 && selected[0] === 'Live', `${roles} tabs, selected ${selected}`);
    assert((await page.locator('[role=tablist]').count()) === 1 && (await page.locator('main[role=tabpanel]').count()) === 1, 'no tablist/tabpanel');
    await page.locator('#tab-live').focus();
    await page.keyboard.press('ArrowRight');
    assert(await page.locator('#tab-calibrate').getAttribute('aria-selected') === 'true', 'ArrowRight did not move to Calibrate');
    await page.click('#tab-live');
    assert((await page.locator('a.skip-link[href="#screen"]').count()) === 1, 'no skip link');
    // Arrow key on the motion selector while recording (the last recording was not exported: discard it).
    await page.click('#record');
    await page.click('#record-confirm-replace', { timeout: 3000 });
    await waitFor(async () => (await page.locator('#record').innerText()) === 'Stop', 3000, 'recording');
    const motion = await page.locator('#sim-motion').inputValue();
    await page.locator('#sim-motion').focus();
    await page.keyboard.press('ArrowDown');
    await page.waitForTimeout(500);
    assert((await page.locator('#record').innerText()) === 'Stop', 'the arrow key stopped the recording');
    assert(await page.locator('#sim-motion').inputValue() === motion, 'the motion switched at once');
    await page.waitForSelector('#sim-confirm', { timeout: 2000 });
    await page.click('#sim-confirm-keep');
    await page.click('#record');
    // Notices of a file go when the next loads.
    await importFile(TRIAL);
    await waitFor(async () => /PyShoe trial/.test(await page.locator('#board-messages').innerText()), 5000, 'the PyShoe note');
    await importFile(WALK);
    await page.waitForTimeout(300);
    const msgs = await page.locator('#board-messages').innerText();
    assert(!/PyShoe trial/.test(msgs), `the PyShoe note stayed: ${msgs}`);
    await page.click('#about summary');
    const about = await page.locator('#about').innerText();
    assert(/imu-lab \d+\.\d+\.\d+/.test(about) && /x-io NGIMU file/.test(await page.locator('#about-recording-board').innerText()), about.slice(0, 200));
    await page.click('#about summary');
    return `5 tabs, arrow keys move; motion kept at ${motion} while recording; About: ${about.split('\n')[0]}`;
  });

  await check('State 7: an imucal annotated session (raw counts) says "raw counts (unit unknown)" on Live, Position and Calibrate, and its calibration says what its T and bias are in', async () => {
    const xioAcc = await page.locator('#live-acc').getAttribute('aria-label');
    assert(/^Accelerometer \(m\/s\^2\)/.test(xioAcc || ''), `x-io walk: ${xioAcc}`);
    await importFile(IMUCAL);
    const label = async (id, re) => waitFor(async () => {
      const a = (await page.locator(id).getAttribute('aria-label')) || '';
      return re.test(a) ? a : '';
    }, 5000, `${id} labelled`);
    const acc = await label('#live-acc', /^Accelerometer \(raw counts \(unit unknown\)\)/);
    const gyr = await label('#live-gyr', /^Gyrometer \(raw counts \(unit unknown\)\)/);
    assert(!/m\/s\^2/.test(acc) && !/rad\/s/.test(gyr), `${acc} | ${gyr}`);
    // Position: the track would read counts as m/s^2 and rad/s: said before and on its axes.
    await page.click('#tab-position');
    const warn = await page.locator('#position-units').innerText({ timeout: 3000 });
    assert(/accelerometer is in raw counts \(unit unknown\)/.test(warn) && /not m\/s\^2 and rad\/s/.test(warn), warn);
    await page.click('#position-compute');
    await page.waitForTimeout(300);
    await waitFor(async () => !(await page.locator('#position-progress').count()), 90000, 'the track');
    const xyz = (await page.locator('#position-xyz').getAttribute('aria-label')) || '';
    assert(/not m: raw counts read as m\/s\^2/.test(xyz), `position plot: ${xyz.slice(0, 120)}`);
    const phone = await fitsPhone(page, '#position-units');
    assert(phone.ok, `at 390 px: ${JSON.stringify(phone.fit)}`);
    // Calibrate: the pose ticks, the result's T and bias, the before/after plot.
    await page.click('#tab-calibrate');
    await page.click('#step-acc');
    const tick = await waitFor(async () => {
      const t = await page.locator('#acc-poses li').allInnerTexts();
      return t.length >= 6 ? t[0] : '';
    }, 10000, 'six poses ticked');
    assert(/\) raw counts \(unit unknown\)$/.test(tick), tick);
    await page.click('#solve-improved');
    const imp = page.locator('#step-body-acc .result[data-method="improved"]');
    await page.waitForSelector('#step-body-acc .result[data-method="improved"] .solved, #step-body-acc .result[data-method="improved"] .error', { timeout: 60000 });
    const text = await imp.textContent();
    assert(/bias \(raw counts \(unit unknown\)\)/.test(text) && /T \(measured = T true \+ bias\), raw counts \(unit unknown\) per m\/s\^2/.test(text), text.slice(0, 400));
    assert(/T is in counts per m\/s\^2 and the bias in counts; the corrected values are in m\/s\^2/.test(text), text.slice(0, 600));
    const plot = await label('#acc-before-after', /m\/s\^2 calibrated; raw in raw counts \(unit unknown\)/);
    // The six-position residual is measured minus modelled counts: in counts, and said so (quality_labels).
    const resid = (await imp.locator('table.numbers tr', { hasText: 'rms residual' }).allInnerTexts()).join(' | ');
    assert(/computed on the measured values, not m\/s\^2/.test(resid) && /[0-9] raw counts \(unit unknown\)$/.test(resid.trim()), `residual row: ${resid}`);
    // Saved and exported, the file says what T and bias are in (measured_unit), beside unit m/s^2.
    // Into the set to save: already in use (an improved result that did not fail goes in), or pressed in.
    if (await imp.locator('button.use-anyway').count()) {
      await imp.locator('details summary').first().click();
      await imp.locator('button.use-anyway').click();
    } else if (await imp.locator('button.use-result:not([disabled])').count()) {
      await imp.locator('button.use-result').click();
    }
    await page.click('#step-save');
    await page.fill('#save-name', 'imucal counts');
    await page.click('#save-calibration');
    await page.waitForSelector('#calibrate-notice:has-text("saved as")', { timeout: 10000 });
    await page.click('#tab-library');
    const row = page.locator('.library-row[data-name="imucal counts"]').first();
    const libResid = (await row.locator('.quality-list li', { hasText: 'rms residual' }).allInnerTexts()).join(' | ');
    assert(/^accelerometer: rms residual of \|a\| against g \(computed on the measured values, not m\/s\^2\) [0-9.]+ raw counts \(unit unknown\)$/.test(libResid), `library: ${libResid}`);
    const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 10000 }), row.locator('button.export').click()]);
    const out = path.join(TMP, 'imucal-counts-' + dl.suggestedFilename());
    await dl.saveAs(out);
    const saved = JSON.parse(fs.readFileSync(out, 'utf8'));
    assert(saved.accelerometer.measured_unit === 'raw counts (unit unknown)' && saved.accelerometer.unit === 'm/s^2', JSON.stringify(saved.accelerometer).slice(0, 300));
    assert(/T is in counts per m\/s\^2 and the bias in counts/.test(saved.accelerometer.notes), saved.accelerometer.notes);
    await page.click('#tab-calibrate');
    await page.click('#step-mag');
    return `Live: "${acc.slice(0, 60)}"; Position: "${warn.slice(0, 80)}..."; pose "${tick}"; plot "${plot.slice(0, 90)}"; residual "${resid}"; library "${libResid}"; file: measured_unit "${saved.accelerometer.measured_unit}", unit ${saved.accelerometer.unit}`;
  });

  await check('State 4: a Thesis run left on another tab finishes, and its figures stay across tab changes', async () => {
    await page.click('#tab-thesis');
    await page.selectOption('#thesis-passes', 'quick');
    await page.click('#thesis-run');
    await page.waitForSelector('#thesis-progress', { timeout: 10000 });
    await page.click('#tab-live');
    await page.waitForTimeout(2000);
    await page.click('#tab-thesis');
    assert(await page.locator('#thesis-passes').inputValue() === 'quick', 'the passes choice reset');
    await page.waitForSelector('#thesis-figures:not([hidden])', { timeout: 300000 });
    const text = await page.locator('#thesis-fig-6-1-text').innerText();
    await page.click('#tab-position');
    await page.click('#tab-thesis');
    await page.waitForSelector('#thesis-figures:not([hidden])', { timeout: 3000 });
    assert((await page.locator('#thesis-fig-6-1-text').innerText()) === text, 'the figures changed');
    return text.slice(0, 100);
  });
  await page.close();
}
