// End-to-end checks of the app around the screens (messages, Web Serial states, phone layout, files and links, accessibility, console).
// Called by e2e.mjs with its harness: { check, assert, waitFor, browser, context, page, shot, OUT, TMP, DIST, server, pageErrors }.
// Each check opens its own page (and context where storage or permissions matter), so they do not depend on each other.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { fakeSerialScript } from './fake-serial-board.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));

async function statNumber(page, label) {
  const text = await page.locator('#live-stats').innerText();
  const m = text.match(new RegExp(`${label}\\s+(\\d+)`));
  return m ? Number(m[1]) : NaN;
}

async function recordingSamples(page) {
  const info = await page.locator('#recording-info').innerText();
  return Number((info.match(/(\d+) samples/) || [])[1]);
}

// A fresh context (own storage) and page on the app, waiting until the simulated board streams.
async function openApp(h, { viewport = { width: 1400, height: 1000 }, deviceScaleFactor = 1, init, query = '', permissions } = {}) {
  const context = await h.browser.newContext({ viewport, deviceScaleFactor, acceptDownloads: true });
  if (permissions) await context.grantPermissions(permissions, { origin: h.server.url });
  if (init) await context.addInitScript(init);
  const page = await context.newPage();
  const consoleLines = [];
  const failedLoads = [];
  page.on('console', (m) => consoleLines.push(`${m.type()}: ${m.text()}`));
  page.on('worker', (w) => {
    try {
      w.on('console', (m) => consoleLines.push(`worker ${m.type()}: ${m.text()}`));
    } catch {
      /* older playwright: worker messages come through the page */
    }
  });
  page.on('pageerror', (e) => consoleLines.push(`pageerror: ${e}`));
  page.on('response', (r) => {
    if (r.status() >= 400) failedLoads.push(`${r.status()} ${r.url()}`);
  });
  await page.goto(h.server.url + query, { waitUntil: 'load' });
  await page.waitForSelector('#tab-live', { timeout: 30000 });
  return { context, page, consoleLines, failedLoads };
}

async function waitStreaming(h, page) {
  await h.waitFor(async () => (await statNumber(page, 'frames')) > 20, 20000, 'frames > 20');
}

// A calibration file without dates (as another tool would write it), in the documented format: the library
// dates it when it is saved, so what it exports and shares carries the date.
function undatedCalibration(h) {
  const file = path.join(h.TMP, 'app-desk-board.json');
  const sensor = (T, bias, unit) => ({ T, bias, unit, method: 'improved: e2e fixture', samples: 1000, passes: 2, quality: { spread_pct: 0.8 } });
  const cal = {
    version: 1,
    name: 'desk board',
    board: 'TM4C123 + CJMCU-10DOF',
    magnetometer: sensor([[1.2, 0.01, -0.04], [0.01, 0.98, -0.09], [0.04, -0.03, 0.81]], [-21.5, 11.0, -50.3], 'uT'),
    gyrometer: sensor([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [0.01, -0.02, 0.003], 'rad/s'),
  };
  fs.writeFileSync(file, JSON.stringify(cal, null, 2));
  return file;
}

// Opens the Library with one calibration imported from `file`; returns the row's name.
async function libraryWithOne(h, page, file) {
  await page.click('#tab-library');
  await page.setInputFiles('#library-import', file);
  await page.waitForSelector('.library-row', { timeout: 10000 });
  return page.locator('.library-row').first().getAttribute('data-name');
}

export async function runAppChecks(h) {
  const { check, assert, waitFor } = h;

  // ---- 5. Recordings cannot be silently spliced; messages on every screen, counted, cleared.
  await check('app 5: a source change while recording stops the recording with a sentence', async () => {
    const { context, page } = await openApp(h);
    try {
      await waitStreaming(h, page);
      await page.click('#record');
      await waitFor(async () => (await recordingSamples(page)) > 100, 10000, 'recording > 100 samples');
      await page.selectOption('#sim-motion', 'static-poses');
      // While recording the switch is asked first (issue 18: an arrow key must not end a recording).
      await page.click('#sim-confirm-switch', { timeout: 3000 });
      const msg = await page.waitForSelector('#board-messages li[data-topic="recording"]', { timeout: 5000 });
      const text = await msg.innerText();
      assert(/Recording stopped because the source changed/.test(text), `message: ${text}`);
      assert((await page.locator('#record').innerText()) === 'Record', 'still recording after the source changed');
      const n0 = await recordingSamples(page);
      await page.waitForTimeout(1000);
      const n1 = await recordingSamples(page);
      assert(n0 === n1, `the recording grew from ${n0} to ${n1} samples after it was stopped`);
      const all = await page.locator('#board-messages').innerText();
      assert(!/strictly increasing/.test(all), `spliced samples were rejected: ${all}`);
      // The message shows on every screen, not only Live.
      for (const tab of ['calibrate', 'library', 'position']) {
        await page.click(`#tab-${tab}`);
        const shown = await page.locator('#board-messages li[data-topic="recording"]').isVisible();
        assert(shown, `the message is not shown on ${tab}`);
      }
      // Its cause gone (a new recording started), it clears.
      await page.click('#tab-live');
      await page.click('#record');
      // The stopped recording was not exported: Record asks before replacing it.
      await page.click('#record-confirm-replace', { timeout: 3000 });
      await waitFor(async () => (await page.locator('#board-messages li[data-topic="recording"]').count()) === 0, 3000, 'message cleared');
      await page.click('#record');
      return `${text.slice(0, 90)}...; kept ${n1} samples`;
    } finally {
      await context.close();
    }
  });

  await check('app 5: a repeated message is one line with a count', async () => {
    const { context, page } = await openApp(h);
    try {
      // A broken share link, opened twice in this tab.
      for (const hash of ['#cal=***', '#other', '#cal=***']) {
        await page.evaluate((x) => {
          location.hash = x;
        }, hash);
        await page.waitForTimeout(300);
      }
      const lines = page.locator('#board-messages li', { hasText: 'share link does not carry' });
      await waitFor(async () => (await lines.count()) === 1 && (await lines.getAttribute('data-count')) === '2', 5000, 'one line, count 2');
      const text = await lines.innerText();
      assert(/\(2 times\)/.test(text), text);
      // Dismissable.
      await lines.locator('button.dismiss').click();
      await waitFor(async () => (await lines.count()) === 0, 3000, 'dismissed');
      return text.replace(/\s+/g, ' ').slice(0, 100);
    } finally {
      await context.close();
    }
  });

  // ---- 6. Web Serial states, against a fake navigator.serial streaming real wire frames.
  await check('app 6: Web Serial says what is happening (picker, connected with config, unplugged, replugged)', async () => {
    const { context, page } = await openApp(h, { init: fakeSerialScript });
    try {
      await waitStreaming(h, page);
      await page.selectOption('#source-kind', 'serial');
      const name = await page.locator('#source-name').innerText();
      assert(!/simulated/.test(name), `the header still says: ${name}`);
      await page.waitForTimeout(400);
      const frames0 = await statNumber(page, 'frames');
      assert(frames0 === 0, `the counters were not reset: frames ${frames0}`);
      await page.click('#serial-connect');
      const picking = await page.locator('#serial-state').innerText();
      assert(/choose the board in the browser's list/.test(picking), `while the picker is open: ${picking}`);
      await page.evaluate(() => window.__fakeSerial.choose());
      await waitFor(async () => /connected at 115200 baud: (?!waiting)/.test(await page.locator('#serial-state').innerText()), 5000, 'config sentence');
      const connected = await page.locator('#serial-state').innerText();
      await waitFor(async () => (await statNumber(page, 'frames')) > 50, 5000, 'frames from the fake board');
      assert(/on Web Serial/.test(await page.locator('#source-name').innerText()), 'header does not name Web Serial');
      await page.evaluate(() => window.__fakeSerial.unplug());
      await waitFor(async () => /unplugged/.test(await page.locator('#serial-state').innerText()), 5000, 'unplugged state');
      assert((await page.locator('#serial-connect').innerText()) === 'Reconnect', 'no Reconnect after the unplug');
      await page.evaluate(() => window.__fakeSerial.replug());
      await waitFor(async () => /plugged in again/.test(await page.locator('#serial-state').innerText()), 5000, 'replugged state');
      await page.click('#serial-connect');
      await waitFor(async () => /connected at 115200 baud/.test(await page.locator('#serial-state').innerText()), 5000, 'reconnected');
      const opens = await page.evaluate(() => window.__fakeSerial.opens);
      assert(opens === 2, `the port was opened ${opens} times`);
      await h.shot('web-serial-connected');
      return connected.slice(0, 110);
    } finally {
      await context.close();
    }
  });

  // ---- 7. Phone layout: nothing wider than the screen, every control within it and big enough to tap.
  await check('app 7: at 390x844 every screen fits the width and every control is tappable', async () => {
    const file = undatedCalibration(h);
    const { context, page } = await openApp(h, { viewport: { width: 390, height: 844 } });
    try {
      const report = [];
      const name = await libraryWithOne(h, page, file);
      for (const tab of ['live', 'calibrate', 'library', 'position']) {
        await page.click(`#tab-${tab}`);
        await page.waitForTimeout(600);
        if (tab === 'calibrate') {
          // Every step's controls.
          for (const step of ['mag', 'gyr', 'acc', 'save']) {
            await page.click(`#step-${step}`);
            await page.waitForTimeout(200);
            report.push(await layoutProblems(page, `${tab}/${step}`));
          }
        } else {
          if (tab === 'library') await page.locator('.library-row button', { hasText: 'Share link' }).first().click();
          report.push(await layoutProblems(page, tab));
        }
        await page.screenshot({ path: path.join(h.OUT, `phone-${tab}.png`), fullPage: true });
      }
      // The file source's import control sits in the header on every screen.
      await page.selectOption('#source-kind', 'file');
      await page.waitForTimeout(300);
      report.push(await layoutProblems(page, 'file source'));
      await page.selectOption('#source-kind', 'simulated');
      const problems = report.flatMap((r) => r.problems);
      assert(problems.length === 0, problems.slice(0, 4).join(' | '));
      return `${report.map((r) => `${r.where} ${r.width}px, ${r.controls} controls`).join('; ')} (library row "${name}")`;
    } finally {
      await context.close();
    }
  });

  // ---- 8. Files and links.
  await check('app 8: exported and shared calibrations carry their creation date', async () => {
    const file = undatedCalibration(h);
    assert(/"date"/.test(fs.readFileSync(file, 'utf8')) === false, 'the fixture has a date already');
    const { context, page } = await openApp(h);
    try {
      await libraryWithOne(h, page, file);
      const row = page.locator('.library-row').first();
      const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 10000 }), row.locator('button.export').click()]);
      const out = path.join(h.TMP, 'dated-' + dl.suggestedFilename());
      await dl.saveAs(out);
      const text = fs.readFileSync(out, 'utf8');
      assert(!/"date":\s*""/.test(text), `${path.basename(out)} has an empty date`);
      const dates = [...text.matchAll(/"date":\s*"(\d{4}-\d\d-\d\dT[\d:.]+Z)"/g)].map((m) => m[1]);
      assert(dates.length === 2, `expected a date on both sensors, found ${dates.length}`);
      const age = Date.now() - Date.parse(dates[0]);
      assert(age >= 0 && age < 3600e3, `the date ${dates[0]} is not now`);
      // The share link carries the same dated file.
      await row.locator('button', { hasText: 'Share link' }).click();
      const link = await page.locator('#share-link').inputValue();
      const b64 = link.split('#cal=')[1].replace(/-/g, '+').replace(/_/g, '/');
      const shared = Buffer.from(b64, 'base64').toString('utf8');
      assert(shared.includes(`"date":"${dates[0]}"`), `the shared file lacks the date: ${shared.slice(0, 200)}`);
      const shownDate = await row.locator('td[data-label="Date"]').innerText();
      return `${path.basename(out)}: date ${dates[0]} (shown as ${shownDate}), the share link too`;
    } finally {
      await context.close();
    }
  });

  await check('app 8: the docs and the app agree on the largest calibration file', async () => {
    const doc = fs.readFileSync(path.join(here, '..', 'docs', 'calibration-format.md'), 'utf8');
    const m = doc.match(/at most ([\d ]+) bytes/);
    assert(m, 'the format doc does not state the largest file in bytes');
    const max = Number(m[1].replace(/ /g, ''));
    const { context, page } = await openApp(h);
    try {
      await page.click('#tab-library');
      const big = path.join(h.TMP, 'too-big.json');
      fs.writeFileSync(big, '{"format": "imu-lab calibration",' + ' '.repeat(max) + '}');
      await page.setInputFiles('#library-import', big);
      const err = await (await page.waitForSelector('.library [role="alert"]', { timeout: 10000 })).innerText();
      assert(err.includes(`at most ${max} bytes`), `docs say ${max} bytes, the app says: ${err}`);
      return `${max} bytes in both`;
    } finally {
      await context.close();
    }
  });

  await check('app 8: a share link opened in a tab where the app runs imports; Copy link copies it', async () => {
    const file = undatedCalibration(h);
    const a = await openApp(h, { permissions: ['clipboard-read', 'clipboard-write'] });
    const b = await openApp(h);
    try {
      await libraryWithOne(h, a.page, file);
      await a.page.locator('.library-row button', { hasText: 'Share link' }).first().click();
      const link = await a.page.locator('#share-link').inputValue();
      assert(/#cal=/.test(link), `not a share link: ${link}`);
      await a.page.click('#share-copy');
      await waitFor(async () => (await a.page.locator('.share .copied').innerText()) === 'copied', 3000, '"copied"');
      const clip = await a.page.evaluate(() => navigator.clipboard.readText());
      assert(clip === link, 'the clipboard does not hold the link');
      // Tab b runs the app already (empty library); the link is opened in it.
      await b.page.click('#tab-library');
      assert((await b.page.locator('.library-row').count()) === 0, 'library b is not empty');
      await b.page.evaluate((l) => {
        location.hash = new URL(l).hash;
      }, link);
      await b.page.waitForSelector('.library-row', { timeout: 5000 });
      const msg = await b.page.locator('#board-messages').innerText();
      assert(/added to the library/.test(msg), msg);
      return `${link.length} characters; ${msg.split('\n')[0].slice(0, 80)}`;
    } finally {
      await a.context.close();
      await b.context.close();
    }
  });

  await check('app 8: Delete offers Undo, which brings the calibration back', async () => {
    const file = undatedCalibration(h);
    const { context, page } = await openApp(h);
    try {
      const name = await libraryWithOne(h, page, file);
      const row = page.locator('.library-row').first();
      const id = await row.getAttribute('data-id');
      await row.locator('input[type=radio]').click();
      await row.locator('button.danger').click();
      await waitFor(async () => (await page.locator('.library-row').count()) === 0, 3000, 'row deleted');
      await page.click('#library-undo');
      await page.waitForSelector(`.library-row[data-id="${id}"]`, { timeout: 3000 });
      const checked = await page.locator(`.library-row[data-id="${id}"] input[type=radio]`).isChecked();
      assert(checked, 'the restored calibration is no longer the applied one');
      return `"${name}" (${id}) deleted and restored, still applied`;
    } finally {
      await context.close();
    }
  });

  await check('app 8: a recording export starts at t_s = 0', async () => {
    const { context, page } = await openApp(h);
    try {
      await waitStreaming(h, page);
      await page.waitForTimeout(2000);
      await page.click('#record');
      await page.waitForTimeout(1200);
      await page.click('#record');
      const [dl] = await Promise.all([
        page.waitForEvent('download', { timeout: 10000 }),
        page.locator('button', { hasText: 'Export recording' }).click(),
      ]);
      const out = path.join(h.TMP, 'recording-from-zero.csv');
      await dl.saveAs(out);
      const rows = fs.readFileSync(out, 'utf8').split('\n').filter((l) => /^[-\d.]/.test(l));
      const t0 = Number(rows[0].split(',')[0]);
      const t1 = Number(rows[rows.length - 1].split(',')[0]);
      assert(t0 === 0, `the first sample is at t_s = ${t0}`);
      assert(t1 > 0.8 && t1 < 3, `the last sample is at ${t1} s`);
      return `${rows.length} samples, t_s ${t0} .. ${t1.toFixed(3)} s`;
    } finally {
      await context.close();
    }
  });

  // ---- 9. Accessibility.
  await check('app 9: boxes, radios and row buttons have names that include the row name', async () => {
    const file = undatedCalibration(h);
    const { context, page } = await openApp(h);
    try {
      const name = await libraryWithOne(h, page, file);
      const named = [
        ['radio', `Apply "${name}" to the live data`],
        ['button', `Rename "${name}"`],
        ['button', `Export "${name}" as a .json file`],
        ['button', `Share link for "${name}"`],
        ['button', `Delete "${name}"`],
      ];
      for (const [role, label] of named) {
        const n = await page.getByRole(role, { name: label, exact: true }).count();
        assert(n === 1, `no ${role} named '${label}'`);
      }
      await page.getByRole('button', { name: `Share link for "${name}"` }).click();
      assert((await page.getByRole('textbox', { name: /^Share link for cal-\d+/ }).count()) === 1, 'the share-link box has no name');
      await page.getByRole('button', { name: `Rename "${name}"` }).click();
      assert((await page.getByRole('textbox', { name: `New name for "${name}"` }).count()) === 1, 'the rename box has no name');
      return `${named.length + 2} named controls for "${name}"`;
    } finally {
      await context.close();
    }
  });

  await check('app 9: plots have a text alternative with the numbers; messages are a live region; current tab and step marked', async () => {
    const { context, page } = await openApp(h);
    try {
      await waitStreaming(h, page);
      await page.waitForTimeout(1500);
      const alt = await page.locator('#live-acc').getAttribute('aria-label');
      assert(await page.locator('#live-acc').getAttribute('role') === 'img', 'the plot canvas has no img role');
      assert(/^Accelerometer \(m\/s\^2\), last 10 s: x from -?[\d.e-]+ to -?[\d.e-]+, now -?[\d.e-]+; y from .*; z from /.test(alt || ''), `alt text: ${alt}`);
      // Each plot's PNG button is named after its plot.
      const pngNames = await page.locator('figure.plot button', { hasText: 'PNG' }).evaluateAll((bs) => bs.map((b) => b.getAttribute('aria-label')));
      assert(pngNames.length >= 4 && new Set(pngNames).size === pngNames.length && pngNames.includes('Save the live acc plot as PNG'),
        `PNG buttons: ${JSON.stringify(pngNames)}`);
      const live = await page.locator('#board-messages').getAttribute('aria-live');
      assert(live === 'polite', `messages aria-live=${live}`);
      assert((await page.locator('#tab-live').getAttribute('aria-current')) === 'page', 'Live tab not aria-current');
      assert((await page.locator('#tab-library').getAttribute('aria-current')) === null, 'Library tab marked current');
      await page.click('#tab-calibrate');
      await page.click('#step-gyr');
      assert((await page.locator('#step-gyr').getAttribute('aria-current')) === 'step', 'the current step is not aria-current=step');
      assert((await page.locator('#step-mag').getAttribute('aria-current')) === null, 'step 1 still marked current');
      return alt.slice(0, 120);
    } finally {
      await context.close();
    }
  });

  await check('app 9: the 3-D scatter turns with the keyboard', async () => {
    const { context, page } = await openApp(h);
    try {
      await waitStreaming(h, page);
      await page.click('#tab-calibrate');
      await page.click('#step-mag');
      await page.waitForSelector('#mag-live-scatter');
      await page.waitForTimeout(800);
      // A still picture: the stream stopped, a file of magnetometer samples on a sphere (50 uT) imported.
      await page.selectOption('#source-kind', 'file');
      const rows = ['t_s,mag_x,mag_y,mag_z'];
      for (let i = 0; i < 600; i++) {
        const z = 1 - (2 * (i + 0.5)) / 600;
        const r = Math.sqrt(1 - z * z);
        const phi = i * 2.399963;
        rows.push(`${(i * 0.01).toFixed(2)},${(20 + 50 * r * Math.cos(phi)).toFixed(4)},${(-5 + 50 * r * Math.sin(phi)).toFixed(4)},${(-40 + 50 * z).toFixed(4)}`);
      }
      const csv = path.join(h.TMP, 'mag-sphere.csv');
      fs.writeFileSync(csv, rows.join('\n') + '\n');
      await page.setInputFiles('#recording-import', csv);
      await waitFor(async () => /mag-sphere\.csv/.test(await page.locator('#source-name').innerText()), 5000, 'file imported');
      await page.waitForTimeout(800);
      const digest = () =>
        page.evaluate(() => {
          const c = document.getElementById('mag-live-scatter');
          const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
          let hsum = 0;
          for (let i = 0; i < d.length; i += 4) hsum = (hsum * 31 + d[i] + 7 * d[i + 1] + 13 * d[i + 2]) % 1000000007;
          return hsum;
        });
      const before = await digest();
      await page.waitForTimeout(300);
      assert((await digest()) === before, 'the scatter changes without input');
      const tab = await page.locator('#mag-live-scatter').getAttribute('tabindex');
      assert(tab === '0', 'the scatter cannot take the focus');
      await page.focus('#mag-live-scatter');
      await page.keyboard.press('ArrowRight');
      await page.waitForTimeout(300);
      const after = await digest();
      assert(after !== before, 'ArrowRight did not turn the scatter');
      const label = await page.locator('#mag-live-scatter').getAttribute('aria-label');
      assert(/arrow keys/.test(label || '') && /600 points/.test(label || ''), `scatter label: ${label}`);
      return (label || '').slice(0, 100);
    } finally {
      await context.close();
    }
  });

  // ---- 11 (issue 18 item 9). Plots drawn at their displayed size times devicePixelRatio, text >= 10 CSS px.
  await check('app 11: every plot on Live, Calibrate and Position is drawn at its displayed size x devicePixelRatio with tick labels >= 10 CSS px (1280x800 at 2x, 390x844 at 3x), and follows a resize', async () => {
    const report = [];
    for (const [name, viewport, deviceScaleFactor, resized] of [
      ['desktop', { width: 1280, height: 800 }, 2, { width: 900, height: 800 }],
      ['phone', { width: 390, height: 844 }, 3, { width: 844, height: 390 }],
    ]) {
      const { context, page } = await openApp(h, { viewport, deviceScaleFactor, query: '?motion=stop-and-go' });
      try {
        await waitStreaming(h, page);
        await page.click('#record');
        await page.waitForTimeout(3000);
        await page.click('#record');
        await page.waitForTimeout(600);
        const where = [];
        const screens = [
          ['live', async () => {}, ['live-acc', 'live-gyr', 'live-mag', 'live-temp']],
          ['calibrate-mag', async () => { await page.click('#tab-calibrate'); await page.click('#step-mag'); }, ['mag-live-scatter']],
          ['calibrate-gyr', async () => { await page.click('#step-gyr'); }, ['gyr-before']],
          ['calibrate-acc', async () => { await page.click('#step-acc'); }, ['acc-before-after']],
          ['position', async () => {
            await page.click('#tab-position');
            await page.click('#position-compute');
            await page.waitForSelector('#position-summary', { timeout: 30000 });
          }, ['position-xyz', 'position-path', 'position-velocity']],
        ];
        for (const [screen, open, drawn] of screens) {
          await open();
          await page.waitForTimeout(800);
          const plots = await visiblePlots(page);
          const problems = plotSizeProblems(plots, drawn, `${name} ${screen}`);
          assert(problems.length === 0, problems.slice(0, 3).join(' | '));
          const p = plots.find((c) => c.id === drawn[0]);
          where.push(`${screen} ${plots.length} plots, ${p.id} ${p.cssW.toFixed(0)}x${p.cssH.toFixed(0)} CSS -> ${p.w}x${p.h}, font ${p.fontCss} CSS px`);
          await page.screenshot({ path: path.join(h.OUT, `plots-${name}-${screen}.png`), fullPage: true });
        }
        // A resize (a narrower window, a phone turned on its side): the backing stores follow.
        const before = (await visiblePlots(page)).find((c) => c.id === 'position-path');
        await page.setViewportSize(resized);
        await waitFor(async () => {
          const p = (await visiblePlots(page)).find((c) => c.id === 'position-path');
          return p && p.w !== before.w && Math.abs(p.w - p.cssW * p.dpr) <= 2;
        }, 5000, `position-path resized from ${before.w} px`);
        const plots = await visiblePlots(page);
        const problems = plotSizeProblems(plots, ['position-xyz', 'position-path', 'position-velocity'], `${name} resized`);
        assert(problems.length === 0, problems.slice(0, 3).join(' | '));
        const after = plots.find((c) => c.id === 'position-path');
        await page.screenshot({ path: path.join(h.OUT, `plots-${name}-resized.png`), fullPage: false });
        report.push(`${name} ${viewport.width}px at ${deviceScaleFactor}x: ${where.join('; ')}; resized to ${resized.width}px: position-path ${before.w} -> ${after.w} px`);
      } finally {
        await context.close();
      }
    }
    return report.join(' || ');
  });

  // ---- 11. A device pixel ratio change at the same CSS size (another screen, a zoom): plots follow it.
  // Chromium's CDP emulation (Emulation.setDeviceMetricsOverride) changes devicePixelRatio and what the page's
  // `(resolution: Xdppx)` queries match, but fires no `change` event on them (nor a ResizeObserver
  // device-pixel-content-box entry; Chromium 156 headless, checked by hand). So the check keeps the page's
  // real MediaQueryList objects (wrapping matchMedia in an init script), changes the ratio through CDP, asserts
  // the armed query stopped matching, and delivers the `change` event the emulation leaves out.
  await check('app 11: a devicePixelRatio change without a size change (CDP deviceScaleFactor 1 -> 2 -> 1.5 at 1280x800) resizes every plot\'s backing store and redraws it; the resolution query is re-armed for the new ratio', async () => {
    const viewport = { width: 1280, height: 800 };
    const init = () => {
      const real = window.matchMedia.bind(window);
      window.__ratioQueries = [];
      window.matchMedia = (q) => {
        const m = real(q);
        if (/resolution/.test(q)) window.__ratioQueries.push(m);
        return m;
      };
    };
    const { context, page } = await openApp(h, { viewport, deviceScaleFactor: 1, init, query: '?motion=stop-and-go' });
    try {
      await waitStreaming(h, page);
      await page.click('#record');
      await page.waitForTimeout(2000);
      await page.click('#record');
      await page.click('#tab-position');
      await page.click('#position-compute');
      await page.waitForSelector('#position-summary', { timeout: 30000 });
      await page.waitForTimeout(500);
      const drawn = ['position-xyz', 'position-path', 'position-velocity'];
      const at = async (ratio) => {
        const plots = await visiblePlots(page);
        const p = plots.find((c) => c.id === 'position-path');
        return { plots, p, ok: p && p.dpr === ratio && Math.abs(p.w - p.cssW * ratio) <= 2 && Math.abs(p.h - p.cssH * ratio) <= 2 };
      };
      const armed = () => page.evaluate(() => {
        const q = window.__ratioQueries[window.__ratioQueries.length - 1];
        return q ? { media: q.media, matches: q.matches, count: window.__ratioQueries.length } : null;
      });
      const start = await at(1);
      assert(start.ok, `at 1x: ${JSON.stringify(start.p)}`);
      const first = await armed();
      assert(first && first.media === '(resolution: 1dppx)' && first.matches, `armed at 1x: ${JSON.stringify(first)}`);
      const cdp = await context.newCDPSession(page);
      const steps = [];
      for (const ratio of [2, 1.5]) {
        const before = await armed();
        await cdp.send('Emulation.setDeviceMetricsOverride', { ...viewport, deviceScaleFactor: ratio, mobile: false });
        await page.waitForTimeout(200);
        const stale = await page.evaluate(() => {
          const q = window.__ratioQueries[window.__ratioQueries.length - 1];
          return { matches: q.matches, dpr: window.devicePixelRatio };
        });
        assert(stale.dpr === ratio && !stale.matches, `after the override: ${JSON.stringify(stale)} (was ${before.media})`);
        // Same CSS size, no ResizeObserver entry: the plot is still at the old ratio until the query changes.
        const unchanged = (await visiblePlots(page)).find((c) => c.id === 'position-path');
        const previous = steps.length ? 2 : 1;
        assert(Math.abs(unchanged.w - unchanged.cssW * previous) <= 2, `resized without the query: ${unchanged.w} px at ${unchanged.cssW} CSS px`);
        await page.evaluate(() => window.__ratioQueries[window.__ratioQueries.length - 1].dispatchEvent(new Event('change')));
        const now = await waitFor(async () => {
          const r = await at(ratio);
          return r.ok ? r : null;
        }, 5000, `position-path at ${ratio}x`);
        assert(Math.abs(now.p.cssW - start.p.cssW) < 0.5, `CSS width changed: ${start.p.cssW} -> ${now.p.cssW}`);
        const problems = plotSizeProblems(now.plots, drawn, `at ${ratio}x`);
        assert(problems.length === 0, problems.slice(0, 3).join(' | '));
        // Redrawn, not only cleared: the path plot has ink, and its tick font is at the new scale.
        const ink = await page.evaluate(() => {
          const c = document.getElementById('position-path');
          const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
          let n = 0;
          for (let i = 0; i < d.length; i += 4) if (d[i] < 200) n++;
          return n;
        });
        assert(ink > 500, `position-path blank at ${ratio}x (${ink} dark pixels)`);
        assert(Math.abs(now.p.fontPx - now.p.fontCss * ratio) < 0.01, `font ${now.p.fontPx} device px at ${ratio}x`);
        const rearmed = await armed();
        assert(rearmed.media === `(resolution: ${ratio}dppx)` && rearmed.matches && rearmed.count === before.count + 1, `re-armed: ${JSON.stringify(rearmed)}`);
        steps.push(`${ratio}x: ${now.p.cssW.toFixed(0)} CSS -> ${now.p.w}x${now.p.h} px, ${ink} dark px, ${rearmed.media}`);
      }
      await cdp.send('Emulation.clearDeviceMetricsOverride');
      return `position-path at 1x ${start.p.w}x${start.p.h} px; ${steps.join('; ')}`;
    } finally {
      await context.close();
    }
  });

  // ---- 10. Console: no failed load, no deprecation or readback warning, the worker started cleanly.
  await check('app 10: the console is clean (no 404, no deprecated init, no readback warning)', async () => {
    const { context, page, consoleLines, failedLoads } = await openApp(h, { query: '?motion=stop-and-go' });
    try {
      await waitStreaming(h, page);
      await page.selectOption('#sim-distortion', 'none');
      await page.waitForTimeout(500);
      await page.click('#record');
      await page.waitForTimeout(4000);
      await page.click('#record');
      for (const tab of ['calibrate', 'library', 'position']) {
        await page.click(`#tab-${tab}`);
        await page.waitForTimeout(800);
      }
      // The worker starts with the first job.
      await page.click('#position-compute');
      await page.waitForSelector('#position-summary', { timeout: 30000 });
      await page.click('#tab-live');
      await page.waitForTimeout(1500);
      // Read the plots back as a user's PNG export would, several times.
      for (let i = 0; i < 3; i++) {
        await page.evaluate(() => document.querySelectorAll('canvas').forEach((c) => c.getContext('2d').getImageData(0, 0, 10, 10)));
      }
      await page.waitForTimeout(300);
      assert(failedLoads.length === 0, failedLoads.join(' | '));
      const bad = consoleLines.filter((l) => /deprecated|willReadFrequently|readback|error/i.test(l));
      assert(bad.length === 0, bad.slice(0, 3).join(' | '));
      return `${consoleLines.length} console lines, none about init, readback, errors or loads: ${consoleLines.join(' | ').slice(0, 120)}`;
    } finally {
      await context.close();
    }
  });
  await check('app 10: the page wasm is under 1.5 MB (wasm-opt -Oz in the release build)', async () => {
    const wasm = fs.readdirSync(h.DIST).filter((f) => /^imu-lab-web-.*_bg\.wasm$/.test(f));
    assert(wasm.length === 1, `page wasm files: ${wasm.join(', ')}`);
    const bytes = fs.statSync(path.join(h.DIST, wasm[0])).size;
    const worker = fs.statSync(path.join(h.DIST, 'worker_bg.wasm')).size;
    assert(bytes < 1.5e6, `${wasm[0]} is ${bytes} bytes`);
    return `page ${bytes} bytes, worker ${worker} bytes`;
  });
}

// Every plot canvas on screen: its backing store, displayed size (CSS px), the device pixel ratio and the
// tick-label font its drawing used (data-font-px, device px; data-font-css-px, CSS px).
async function visiblePlots(page) {
  return page.evaluate(() =>
    [...document.querySelectorAll('figure.plot canvas')]
      .filter((c) => c.getClientRects().length > 0 && c.getBoundingClientRect().width > 0)
      .map((c) => {
        const r = c.getBoundingClientRect();
        return {
          id: c.id,
          w: c.width,
          h: c.height,
          cssW: r.width,
          cssH: r.height,
          clientW: c.clientWidth,
          dpr: window.devicePixelRatio,
          fontPx: c.dataset.fontPx === undefined ? NaN : Number(c.dataset.fontPx),
          fontCss: c.dataset.fontCssPx === undefined ? NaN : Number(c.dataset.fontCssPx),
        };
      }),
  );
}

// What is wrong with the plots' sizes: a backing store not within 2 px of the displayed size times the ratio,
// a tick font under 10 CSS px (from the font's device px and the canvas's own scale, and as the plot says),
// or one of the `drawn` plots missing or never drawn.
function plotSizeProblems(plots, drawn, where) {
  const problems = [];
  for (const id of drawn) {
    const p = plots.find((c) => c.id === id);
    if (!p) problems.push(`${where}: no visible #${id}`);
    else if (!(p.fontPx > 0)) problems.push(`${where}: #${id} was not drawn (no data-font-px)`);
  }
  for (const p of plots) {
    if (Math.abs(p.w - p.cssW * p.dpr) > 2 || Math.abs(p.h - p.cssH * p.dpr) > 2) {
      problems.push(`${where}: #${p.id} is ${p.w}x${p.h} px displayed at ${p.cssW.toFixed(1)}x${p.cssH.toFixed(1)} CSS px x ${p.dpr}`);
    }
    if (p.fontPx > 0) {
      const shown = (p.fontPx * p.cssW) / p.w;
      if (!(shown >= 10) || !(p.fontCss >= 10)) problems.push(`${where}: #${p.id} tick labels ${shown.toFixed(1)} CSS px (says ${p.fontCss})`);
    }
  }
  return problems;
}

// Everything on the page that is wider than the viewport, and every visible control outside it or too
// small to tap (WCAG 2.5.8: at least 24 x 24 CSS px; the phone style aims at 44).
async function layoutProblems(page, where) {
  return page.evaluate((where) => {
    const vw = document.documentElement.clientWidth;
    const width = document.documentElement.scrollWidth;
    const problems = [];
    if (width > vw) problems.push(`${where}: the page is ${width} px wide on a ${vw} px screen`);
    const controls = [...document.querySelectorAll('button, select, input, a[href], .button, canvas[tabindex]')].filter((e) => {
      const r = e.getBoundingClientRect();
      const s = getComputedStyle(e);
      return r.width > 0 && r.height > 0 && s.visibility !== 'hidden' && !(e.type === 'file');
    });
    for (const e of controls) {
      const r = e.getBoundingClientRect();
      const label = (e.id ? '#' + e.id : '') + ' ' + (e.getAttribute('aria-label') || e.innerText || e.value || e.tagName).slice(0, 30);
      if (r.left < -0.5 || r.right > vw + 0.5) problems.push(`${where}: ${label} is off-screen (${Math.round(r.left)}..${Math.round(r.right)} px)`);
      if (r.width < 24 || r.height < 24) problems.push(`${where}: ${label} is ${Math.round(r.width)} x ${Math.round(r.height)} px`);
    }
    return { where, width, controls: controls.length, problems };
  }, where);
}
