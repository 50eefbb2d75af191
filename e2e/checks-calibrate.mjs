// End-to-end checks of the Calibrate screen (issue 12 items 2-4): guidance that can be met, state that
// survives leaving the screen, honest side-by-side results.
// Called by e2e.mjs with its harness: { check, assert, waitFor, browser, context, page, shot, OUT, TMP, DIST, server, pageErrors }.
// Runs on a page of its own (the default simulated board: tumble with the thesis's distortions, 200 Hz).
import { openPage, fitsPhone } from './harness.mjs';

const num = (text) => Number((String(text).match(/-?\d+(\.\d+)?/) || [NaN])[0]);

// The text of a method's box.
const box = (page, method) => page.locator(`.result[data-method="${method}"]`);

// Record on a step over the stopped recording of an earlier check (never exported): the page asks first
// (issue 18 item 6, as on Live); discard it and record.
async function recordOver(page) {
  await page.click('#calibrate-record');
  await page.click('#calibrate-record-confirm-replace', { timeout: 3000 });
  await page.waitForFunction(() => document.querySelector('#calibrate-record')?.textContent === 'Stop', null, { timeout: 3000 });
}

export async function runCalibrateChecks(h) {
  const { check, assert, waitFor, context, server, pageErrors } = h;
  const page = await openPage(h, '?tab=calibrate', '#step-body-mag');
  const path = await import('node:path');
  const shot = (name) => page.screenshot({ path: path.join(h.OUT, `${name}.png`), fullPage: true });

  let liveGaps = NaN;
  await check('Calibrate 2: the live coverage never goes down and reaches "good enough to solve" within 60 s of tumbling', async () => {
    await page.waitForTimeout(1000);
    await page.click('#calibrate-record');
    const t0 = Date.now();
    const trace = [];
    let reached = null;
    // Simulated time is the samples recorded over the board's 200 Hz (the page's timer may lag wall time).
    const simSeconds = async () => num(await page.locator('#calibrate-samples').innerText()) / 200;
    while (Date.now() - t0 < 90000) {
      await page.waitForTimeout(1000);
      const regions = await page.locator('#mag-live-regions').count() ? num(await page.locator('#mag-live-regions').innerText()) : 0;
      const gaps = await page.locator('#mag-live-gaps').count() ? num(await page.locator('#mag-live-gaps').innerText()) : 100;
      const sim = await simSeconds();
      trace.push([Math.round(sim), regions, gaps]);
      if (trace.length > 1) {
        const [, r0, g0] = trace[trace.length - 2];
        assert(regions >= r0 && gaps <= g0, `the gauge went down: ${JSON.stringify(trace.slice(-2))}`);
      }
      const good = await page.locator('#mag-coverage-state.good').count();
      if (good && !reached) reached = trace[trace.length - 1];
      // A few seconds past the goal, as a user would; never past 60 s of tumbling.
      if ((reached && sim > reached[0] + 4) || sim > 62) break;
    }
    assert(reached && reached[0] < 60, `not good enough within 60 s of tumbling: ${JSON.stringify(trace)}`);
    const sentence = await page.locator('#mag-coverage-state').innerText();
    assert(/Good enough to solve/.test(sentence), sentence);
    await page.click('#calibrate-record');
    await page.waitForTimeout(1500);
    liveGaps = num(await page.locator('#mag-live-gaps').innerText());
    await shot('calibrate-coverage');
    return `good enough after ${reached[0]} s of tumbling (${reached[1]} regions, ${reached[2]} % gaps); at Stop ${await page.locator('#mag-live-regions').innerText()}, ${liveGaps} % gaps`;
  });

  await check('Calibrate 6 (issue 18 item 6): Record on a step asks before replacing a stopped, unexported recording; Cancel keeps it; the question fits 390 px', async () => {
    const before = await page.locator('#calibrate-samples').innerText();
    await page.click('#calibrate-record');
    await page.waitForSelector('#calibrate-record-confirm', { timeout: 3000 });
    const q = await page.locator('#calibrate-record-confirm').innerText();
    assert(/was not exported/.test(q) && /Export it first/.test(q) && /Discard it and record/.test(q), q);
    assert((await page.locator('#calibrate-record').innerText()) === 'Record', 'it started recording anyway');
    await page.click('#step-gyr');
    assert(!(await page.locator('#calibrate-record-confirm').count()), 'the question followed to another step');
    await page.click('#step-mag');
    await page.click('#calibrate-record');
    await page.waitForSelector('#calibrate-record-confirm', { timeout: 3000 });
    const wide = page.viewportSize();
    await page.setViewportSize({ width: 390, height: 844 });
    await page.waitForTimeout(300);
    const fit = await page.evaluate(() => {
      const r = document.querySelector('#calibrate-record-confirm').getBoundingClientRect();
      const buttons = [...document.querySelectorAll('#calibrate-record-confirm button')].map((b) => b.getBoundingClientRect());
      return { right: r.right, scroll: document.documentElement.scrollWidth, inner: window.innerWidth,
        buttons: buttons.every((b) => b.right <= window.innerWidth + 0.5 && b.height >= 24) };
    });
    await shot('calibrate-record-confirm-390');
    await page.setViewportSize(wide);
    assert(fit.scroll <= fit.inner && fit.right <= fit.inner + 0.5 && fit.buttons, `at 390 px: ${JSON.stringify(fit)}`);
    await page.click('#calibrate-record-confirm-cancel');
    await page.waitForTimeout(500);
    const after = await page.locator('#calibrate-samples').innerText();
    assert(after === before && !(await page.locator('#calibrate-record-confirm').count()), `${before} -> ${after}`);
    return `asked: "${q.slice(0, 90)}..."; Cancel kept "${after}"; fits 390 px`;
  });

  let landed = {};
  await check('Calibrate 4: "thesis and improved" runs two jobs and shows the improved one without waiting for the thesis EKF', async () => {
    const t0 = Date.now();
    await page.click('#solve-both');
    await page.waitForSelector('.result[data-method="improved"] .solved', { timeout: 60000 });
    landed.improved = (Date.now() - t0) / 1000;
    const thesisRunning = await box(page, 'thesis').locator('.running').count();
    assert(thesisRunning === 1, `the thesis box is not running while the improved one landed: ${await box(page, 'thesis').innerText()}`);
    // The result's own gaps, on every sample of the recording, with the same definition as the gauge.
    const row = box(page, 'improved').locator('tr', { hasText: 'gaps' });
    const solvedGaps = num(await row.locator('td').nth(1).innerText());
    assert(Math.abs(solvedGaps - liveGaps) <= 1.0, `live gauge ${liveGaps} % gaps, solved result ${solvedGaps} %`);
    // Quality figures read as in the Library: a label and a unit, never the file's key (issue 18 item 8).
    const text = await box(page, 'improved').innerText();
    assert(!/_pct|_ut\b|_ms\b/.test(text) && /gaps.*%/.test(text), `a raw quality key or a missing unit: ${text}`);
    return `improved landed after ${landed.improved.toFixed(1)} s, thesis still running; gaps live ${liveGaps} %, solved ${solvedGaps} %`;
  });

  await check('Calibrate 3: leaving Calibrate keeps the step and results, and a running solve reports on another tab', async () => {
    await page.waitForSelector('.result[data-method="thesis"] .solved, .result[data-method="thesis"] .error', { timeout: 300000 });
    // Solve the thesis method again and leave at once: the job keeps running and its end is announced on Live.
    await page.click('#solve-thesis');
    await page.click('#tab-live');
    await page.waitForSelector('#live-acc', { timeout: 10000 });
    const msg = await waitFor(async () => {
      const t = await page.locator('#board-messages').innerText().catch(() => '');
      return /Calibrate: the thesis magnetometer solve/.test(t) ? t.split('\n').find((l) => /Calibrate:/.test(l)) : '';
    }, 300000, 'the thesis result announced on Live');
    await page.click('#tab-calibrate');
    await page.waitForSelector('#step-body-mag', { timeout: 10000 });
    assert(await box(page, 'improved').locator('.solved').count() === 1, 'the improved result was lost');
    assert(await box(page, 'thesis').locator('.solved').count() === 1, `the thesis result was lost: ${await box(page, 'thesis').innerText()}`);
    // The step survives too.
    await page.click('#step-gyr');
    await page.click('#tab-library');
    await page.click('#tab-calibrate');
    assert(await page.locator('#step-body-gyr').count() === 1, 'the step went back to 1');
    await page.click('#step-mag');
    return msg.slice(0, 140);
  });

  await check('Calibrate 4: a failed result says why and is not offered as "Use this result"', async () => {
    await page.click('#tab-calibrate');
    await page.click('#step-mag');
    const thesis = box(page, 'thesis');
    const failed = await thesis.locator('.failed-reason').count();
    let detail;
    if (failed) {
      detail = `thesis: ${(await thesis.locator('.failed-reason').innerText()).slice(0, 120)}`;
      assert(await thesis.locator('button.use-result').count() === 0, 'a failed thesis result offers "Use this result"');
    } else {
      detail = 'thesis passed';
    }
    // Eight seconds of tumbling leave half the sphere unvisited: the fit is flagged (or refused outright).
    await recordOver(page);
    await page.waitForTimeout(300);
    assert(await box(page, 'improved').locator('.stale').count() === 1, 'the old result is not marked stale after a new recording started');
    await page.waitForTimeout(7700);
    await page.click('#calibrate-record');
    await page.click('#solve-improved');
    await page.waitForSelector('.result[data-method="improved"] .solved:not(.stale), .result[data-method="improved"] .error', { timeout: 30000 });
    const imp = box(page, 'improved');
    const flagged = await imp.locator('.failed-reason').count();
    const reason = flagged ? await imp.locator('.failed-reason').innerText() : await imp.locator('.error').innerText();
    assert(flagged ? /gaps|fit error/.test(reason) : /cannot determine|plane/.test(reason), reason);
    assert(await imp.locator('button.use-result').count() === 0, 'a failed result offers "Use this result"');
    await shot('calibrate-failed');
    return `${detail}; 8 s recording: ${flagged ? 'flagged' : 'refused'}: ${reason.slice(0, 120)}`;
  });

  await check('Calibrate 4: the pose counter counts only the accelerometer step\'s own recording', async () => {
    await page.click('#tab-calibrate');
    await page.click('#step-acc');
    await page.waitForTimeout(1200);
    const before = await page.locator('#acc-pose-count').innerText();
    assert(before.startsWith('0 distinct still poses captured on this step'), before);
    await page.click('button:has-text("Simulated board: still poses")');
    await page.waitForTimeout(500);
    await recordOver(page);
    const n = await waitFor(async () => {
      const t = await page.locator('#acc-pose-count').innerText();
      return num(t) >= 2 ? t : '';
    }, 30000, 'two poses ticked');
    await page.click('#calibrate-record');
    await page.click('#step-mag');
    return `tumble recording: "${before.slice(0, 50)}..."; own recording: "${n.slice(0, 40)}..."`;
  });
  await check('Calibrate (issue 18 items 3, 5): the whole board in one flow fills every step, Save holds the set, the frame check passes, the body frame\'s heading is said to be a gauge (desktop and 390 px)', async () => {
    await page.click('#tab-calibrate');
    await page.click('#step-acc');
    await page.click('button:has-text("Simulated board: still poses")');
    await page.waitForTimeout(500);
    await recordOver(page);
    // The simulated board holds 12 still poses (about 6 s each with its move): wait for 10 distinct ones.
    const count = await waitFor(async () => {
      const t = await page.locator('#acc-pose-count').innerText();
      return num(t) >= 10 ? t : '';
    }, 150000, 'ten distinct still poses');
    assert(/thesis method \(norm-only PSO\): enough/.test(count) && /improved method: enough/.test(count), count);
    await page.click('#calibrate-record');
    await page.click('#solve-all');
    await page.waitForSelector('#step-body-acc .result[data-method="improved"] .solved', { timeout: 120000 });
    const acc = await box(page, 'improved').innerText();
    assert(/frame check passed/.test(acc), `accelerometer box: ${acc.slice(0, 400)}`);
    assert(/Body frame: set by the accelerometer-first calibration; its heading \(rotation about the vertical\) is a gauge/.test(acc), `no heading-gauge note: ${acc.slice(0, 400)}`);
    await page.click('#step-mag');
    const mag = await box(page, 'improved').innerText();
    assert(!/not solved yet/.test(mag) && /calibrated with the other two/.test(mag), `magnetometer step: ${mag.slice(0, 300)}`);
    await page.click('#step-save');
    const save = await page.locator('#step-body-save').innerText();
    assert(/magnetometer, gyrometer, accelerometer/.test(save), save.slice(0, 300));
    const frame = await page.locator('#save-frame-check').innerText();
    assert(/^frame check passed/.test(frame), frame);
    // Issue 18 done-when 1: the result and the set to save say that the body frame's heading is a gauge.
    const gauge = await page.locator('#save-heading-gauge').innerText();
    assert(/accelerometer-first/.test(gauge) && /gauge/.test(gauge) && /0\.30 %/.test(gauge), gauge);
    const phone = await fitsPhone(page, '#save-heading-gauge');
    assert(phone.ok, `at 390 px: ${JSON.stringify(phone.fit)}`);
    await page.click('#step-mag');
    return `${count.slice(0, 60)}...; ${frame.slice(0, 160)}`;
  });
  await check('The whole chain (issue 19 item 2): the whole-board set saved and selected, a stop-and-go line recorded on the simulated board is tracked with the magnetometer (on by default with that set), a later stance confirms north, and drawn north-up the line runs east, as the simulation moves it, though the body frame\'s heading is a gauge', async () => {
    await page.click('#step-save');
    await page.fill('#save-name', 'whole board chain');
    await page.click('#save-calibration');
    await page.waitForSelector('#calibrate-notice:has-text("saved as")', { timeout: 10000 });
    await page.click('#tab-library');
    const row = page.locator('.library-row[data-name="whole board chain"]').first();
    await row.locator('input[type=radio]').check();
    await page.click('#tab-live');
    await page.selectOption('#sim-motion', 'stop-and-go');
    await page.waitForTimeout(800);
    await page.click('#record');
    // The still-pose recording was not exported: Record asks before replacing it.
    await page.click('#record-confirm-replace', { timeout: 3000 });
    await page.waitForTimeout(20000);
    await page.click('#record');
    await page.click('#tab-position');
    assert(await page.locator('#position-magnetometer').isChecked(), 'the magnetometer is off with a set that calibrates it');
    await page.click('#position-compute');
    await page.waitForSelector('#position-summary', { timeout: 60000 });
    await page.waitForSelector('#position-progress', { state: 'detached', timeout: 60000 });
    const line = await page.locator('#position-summary-line').innerText();
    const bearing = num(line.match(/points at a bearing of (\d+) deg/)?.[1]);
    const later = num(line.match(/(\d+) later stances? agreed/)?.[1]);
    assert(Number.isFinite(bearing) && later > 0, line.slice(-400));
    await page.check('#position-north-up');
    await page.waitForTimeout(600);
    const label = await page.locator('#position-path').getAttribute('aria-label');
    const range = (axis) => (label.match(new RegExp(`${axis} \\(m\\) from (\\S+) to ([^,;]+)`)) || []).slice(1).map(Number);
    const [e0, e1] = range('east');
    const [n0, n1] = range('north');
    assert(e1 - e0 > 0.95 && e1 - e0 < 1.05 && e1 > 0.9, `east span ${e0}..${e1}: ${label.slice(0, 300)}`);
    assert(Math.max(Math.abs(n0), Math.abs(n1)) < 0.05, `north span ${n0}..${n1}: ${label.slice(0, 300)}`);
    return `x axis at bearing ${bearing} deg (${later} later stances agreed); north-up: east ${e0}..${e1} m, north ${n0}..${n1} m`;
  });
  await page.close();
}
