// End-to-end test of the imu-lab web app in a real browser.
//
// Serves the `trunk build --release` output (DIST, default ../dist) on 127.0.0.1, drives Debian's Chromium with
// playwright-core, and checks what a user does: the page opens, the simulated board streams, the plots are drawn
// (canvas pixels read back), a magnetometer calibration runs to the end in the worker, is saved, is found in the
// library after a reload, is exported as a file and imported again; a bad file is rejected; the Position screen
// tracks a recording in the worker (ZUPT and the thesis pipeline); a plot exports as PNG. Screenshots of each screen go to OUT (default
// ../test-output/screenshots). Prints one line per check and a closing "N passed, N failed"; exits 1 on failure.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { inkedPixels, colouredPixels } from './browser.mjs';
import { runCalibrateChecks } from './checks-calibrate.mjs';
import { runAppChecks } from './checks-app.mjs';
import { runThesisChecks } from './checks-thesis.mjs';
import { runPositionChecks } from './checks-position.mjs';
import { runBoardChecks } from './checks-board.mjs';
import { runStateChecks } from './checks-state.mjs';
import { tally, check, assert, waitFor, openSuite } from './harness.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const DIST = path.resolve(process.env.DIST || path.join(here, '..', 'dist'));
const OUT = path.resolve(process.env.OUT || path.join(here, '..', 'test-output', 'screenshots'));
const DOCS = path.resolve(path.join(here, '..', 'docs', 'screenshots'));
const TMP = path.resolve(path.join(OUT, '..', 'e2e-files'));

async function statNumber(page, label) {
  const text = await page.locator('#live-stats').innerText();
  const m = text.match(new RegExp(`${label}\\s+(\\d+)`));
  return m ? Number(m[1]) : NaN;
}

async function main() {
  fs.mkdirSync(OUT, { recursive: true });
  fs.mkdirSync(TMP, { recursive: true });
  fs.mkdirSync(DOCS, { recursive: true });
  const { server, browser, context, page, pageErrors, shot } = await openSuite(DIST, OUT);

  try {
    await check('the page opens and mounts the app', async () => {
      await page.goto(server.url, { waitUntil: 'load' });
      await page.waitForSelector('#tab-live', { timeout: 30000 });
      return await page.title();
    });

    await check('the simulated board streams (frames counted, rate shown)', async () => {
      const frames = await waitFor(async () => {
        const f = await statNumber(page, 'frames');
        return f > 50 ? f : 0;
      }, 20000, 'frames > 50');
      const rate = (await page.locator('#live-stats').innerText()).match(/(\d+)\s*Hz/);
      assert(rate && Number(rate[1]) > 10, `rate not shown: ${rate}`);
      return `${frames} frames, ${rate[1]} Hz`;
    });

    await check('all four live plots are drawn (canvas pixels are not blank)', async () => {
      await page.waitForTimeout(1500);
      const counts = {};
      for (const id of ['live-acc', 'live-gyr', 'live-mag', 'live-temp']) {
        counts[id] = await colouredPixels(page, id);
        assert(counts[id] > 200, `${id} has only ${counts[id]} coloured pixels`);
      }
      await shot('live');
      return Object.entries(counts).map(([k, v]) => `${k} ${v}`).join(', ');
    });

    await check('a plot exports as PNG', async () => {
      const [dl] = await Promise.all([
        page.waitForEvent('download', { timeout: 10000 }),
        page.locator('figure:has(#live-acc) button', { hasText: 'PNG' }).click(),
      ]);
      const file = path.join(TMP, dl.suggestedFilename());
      await dl.saveAs(file);
      const head = fs.readFileSync(file).subarray(0, 8);
      assert(head[1] === 0x50 && head[2] === 0x4e && head[3] === 0x47, 'not a PNG file');
      return `${dl.suggestedFilename()}, ${fs.statSync(file).size} bytes`;
    });

    await check('Record / Stop on Live keeps a recording', async () => {
      await page.click('#record');
      await page.waitForTimeout(1500);
      await page.click('#record');
      const info = await page.locator('#recording-info').innerText();
      const n = Number((info.match(/(\d+) samples/) || [])[1]);
      assert(n > 100, `recording has ${n} samples`);
      return info;
    });

    let savedName = 'e2e magnetometer';
    await check('a magnetometer calibration runs to the end in the worker', async () => {
      await page.click('#tab-calibrate');
      await page.click('#step-mag');
      await page.waitForSelector('#mag-live-scatter');
      await page.click('#calibrate-record');
      // The Live recording above was not exported: Record asks first (issue 18 item 6).
      await page.click('#calibrate-record-confirm-replace', { timeout: 3000 });
      // Tumble until the gauge says the sphere is covered well enough to solve (the simulated board tumbles by
      // default; about 45 s): a shorter recording's fit is flagged as failed and not put in the calibration.
      await page.waitForSelector('#mag-coverage-state.good', { timeout: 90000 });
      const live = await inkedPixels(page, 'mag-live-scatter');
      assert(live > 500, `live scatter has ${live} inked pixels`);
      await page.click('#calibrate-record');
      await page.click('#solve-both');
      await page.waitForSelector('.result[data-method="improved"] .solved, .result[data-method="improved"] .error', {
        timeout: 120000,
      });
      await page.waitForSelector('.result[data-method="thesis"] .solved, .result[data-method="thesis"] .error', {
        timeout: 180000,
      });
      const improvedErr = await page.locator('.result[data-method="improved"] .error').count();
      assert(improvedErr === 0, await page.locator('.result[data-method="improved"]').innerText());
      const thesis = await page.locator('.result[data-method="thesis"]').innerText();
      await page.waitForTimeout(500);
      const after = await inkedPixels(page, 'mag-before-after');
      assert(after > 500, `before/after scatter has ${after} inked pixels`);
      await shot('calibrate-magnetometer');
      return `thesis: ${thesis.includes('Use this result') ? 'solved' : thesis.slice(0, 80)}`;
    });

    await check('the calibration is saved to the library', async () => {
      await page.click('#step-save');
      await page.fill('#save-name', savedName);
      await page.click('#save-calibration');
      const notice = await page.waitForSelector('#calibrate-notice:has-text("saved as")', { timeout: 10000 });
      return await notice.innerText();
    });

    await check('after a reload the calibration is in the library', async () => {
      await page.reload({ waitUntil: 'load' });
      await page.waitForSelector('#tab-library', { timeout: 30000 });
      await page.click('#tab-library');
      await page.waitForSelector(`.library-row[data-name="${savedName}"]`, { timeout: 10000 });
      await shot('library');
      return `${await page.locator('.library-row').count()} entries`;
    });

    let exported;
    await check('the calibration exports as a .json file', async () => {
      const row = page.locator(`.library-row[data-name="${savedName}"]`);
      const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 10000 }), row.locator('button.export').click()]);
      exported = path.join(TMP, dl.suggestedFilename());
      await dl.saveAs(exported);
      const json = JSON.parse(fs.readFileSync(exported, 'utf8'));
      const text = JSON.stringify(json);
      assert(text.includes('magnetometer'), 'the file has no magnetometer calibration');
      return `${dl.suggestedFilename()}, ${fs.statSync(exported).size} bytes`;
    });

    await check('a bad calibration file is rejected with the reason and the library is unchanged', async () => {
      const before = await page.locator('.library-row').count();
      const bad = path.join(TMP, 'broken.json');
      fs.writeFileSync(bad, '{"format": "imu-lab calibration", "version": 1, "magnetometer": {"model": {"t": [1, 2]');
      await page.setInputFiles('#library-import', bad);
      const err = await page.waitForSelector('.library [role="alert"]', { timeout: 10000 });
      const after = await page.locator('.library-row').count();
      assert(after === before, `library changed from ${before} to ${after} entries`);
      return (await err.innerText()).slice(0, 100);
    });

    await check('the exported file imports again', async () => {
      // Delete it first, so the import must recreate it.
      await page.locator(`.library-row[data-name="${savedName}"] button.danger`).click();
      await waitFor(async () => (await page.locator(`.library-row[data-name="${savedName}"]`).count()) === 0, 5000, 'deletion');
      await page.setInputFiles('#library-import', exported);
      await page.waitForSelector(`.library-row[data-name="${savedName}"]`, { timeout: 10000 });
      return await page.locator('.library .notice').innerText();
    });

    await check('selecting the calibration applies it to the live data', async () => {
      await page.locator(`.library-row[data-name="${savedName}"] input[type=radio]`).click();
      await page.click('#tab-live');
      // Made on this simulated board (thesis's distortions), it is applied here, and Live says with which calibration.
      await waitFor(async () => /calibrated with /.test(await page.locator('#live-calibration').innerText()), 5000, 'applied');
      await page.waitForTimeout(1500);
      const mag = await colouredPixels(page, 'live-mag');
      assert(mag > 200, `live-mag has ${mag} coloured pixels`);
      return `live-mag ${mag} coloured pixels`;
    });

    await check('the Position screen integrates a recording', async () => {
      // A perfect simulated sensor (the thesis's distortions would need all three calibrations first), so
      // the recording starts with the board at rest, as the thesis pipeline requires.
      await page.selectOption('#sim-distortion', 'none');
      await page.selectOption('#sim-motion', 'stop-and-go');
      await page.waitForTimeout(500);
      // The page was reloaded after the Calibrate recording, so there is no recording to replace: Record
      // starts at once, without asking (checks-state.mjs checks the question over an unexported recording).
      await page.click('#record');
      await page.waitForTimeout(300);
      assert((await page.locator('#record-confirm-replace').count()) === 0, 'Record asked to replace a recording the reload had dropped');
      await page.waitForTimeout(4700);
      await page.click('#record');
      await page.click('#tab-position');
      // The track runs in the worker: the progress bar (with Cancel) shows while it runs.
      await page.evaluate(() => {
        window.__progressSeen = false;
        new MutationObserver(() => {
          if (document.querySelector('#position-progress') && document.querySelector('#position-cancel')) {
            window.__progressSeen = true;
          }
        }).observe(document.body, { childList: true, subtree: true });
      });
      await page.click('#position-compute');
      await page.waitForSelector('#position-summary', { timeout: 20000 });
      await page.waitForSelector('#position-progress', { state: 'detached', timeout: 20000 });
      assert(await page.evaluate(() => window.__progressSeen), 'no progress bar was shown while tracking');
      await page.waitForTimeout(300);
      for (const id of ['position-xyz', 'position-path']) {
        const n = await colouredPixels(page, id);
        assert(n > 100, `${id} has ${n} coloured pixels`);
      }
      await shot('position');
      return (await page.locator('#position-summary').innerText()).replace(/\s+/g, ' ').slice(0, 120);
    });

    await check('the Position screen runs the thesis pipeline in the worker too', async () => {
      const before = await page.locator('#position-summary-line').innerText();
      await page.selectOption('#position-method', 'thesis');
      await page.click('#position-compute');
      await page.waitForFunction(
        (b) => {
          const l = document.querySelector('#position-summary-line');
          if (document.querySelector('#position-progress')) return false;
          return document.querySelector('.position [role=alert]') || (l && l.innerText !== b);
        },
        before,
        { timeout: 20000 },
      );
      const alert = await page.locator('.position [role=alert]').count();
      assert(alert === 0, 'the thesis track failed: ' + (alert ? await page.locator('.position [role=alert]').innerText() : ''));
      const n = await colouredPixels(page, 'position-xyz');
      assert(n > 100, `position-xyz has ${n} coloured pixels`);
      await page.selectOption('#position-method', 'zupt');
      return (await page.locator('#position-summary-line').innerText()).slice(0, 100);
    });

    await check('the Web Serial choice says what it can do', async () => {
      await page.selectOption('#source-kind', 'serial');
      const connect = await page.locator('#serial-connect').count();
      const unsupported = await page.locator('#serial-unsupported').count();
      assert(connect + unsupported === 1, 'neither a Connect button nor an explanation');
      await page.selectOption('#source-kind', 'simulated');
      return connect ? 'Connect button shown' : await page.locator('#serial-unsupported').innerText();
    });

    // Further checks, one module per area: each gets the harness and a fresh page of its own where it needs one.
    const harness = { check, assert, waitFor, browser, context, page, shot, OUT, TMP, DIST, server, pageErrors };
    await runCalibrateChecks(harness);
    await runAppChecks(harness);
    await runThesisChecks(harness);
    await runPositionChecks(harness);
    await runBoardChecks(harness);
    await runStateChecks(harness);

    await check('no uncaught error in the page', async () => {
      const serious = pageErrors.filter((e) => !/favicon/.test(e));
      assert(serious.length === 0, serious.slice(0, 3).join(' | '));
    });

    const live = path.join(OUT, 'live.png');
    if (fs.existsSync(live)) fs.copyFileSync(live, path.join(DOCS, 'live.png'));
    const cal = path.join(OUT, 'calibrate-magnetometer.png');
    if (fs.existsSync(cal)) fs.copyFileSync(cal, path.join(DOCS, 'calibrate-magnetometer.png'));
  } finally {
    await browser.close();
    await server.close();
  }
  if (tally.failures.length) console.log(`failed: ${tally.failures.join('; ')}`);
  console.log(`${tally.passed} passed, ${tally.failed} failed`);
  process.exit(tally.failed === 0 ? 0 : 1);
}

main().catch((e) => {
  console.log(`FAIL e2e harness: ${e && e.stack ? e.stack : e}`);
  console.log(`${tally.passed} passed, ${tally.failed + 1} failed`);
  process.exit(1);
});
