// End-to-end checks of the "Thesis ch. 6" screen (issue 11 part 2): the figures 6.1-6.12 from the
// reproduction's runs, computed in the worker and drawn on canvas.
// Called by e2e.mjs with its harness: { check, assert, waitFor, browser, context, page, shot, OUT, TMP, DIST, server, pageErrors }.

import { openPage } from './harness.mjs';
import { colouredPixels } from './browser.mjs';

const num = (text) => Number((String(text).match(/-?\d+(\.\d+)?/) || [NaN])[0]);

export async function runThesisChecks(h) {
  const { check, assert, context, server, pageErrors } = h;
  const page = await openPage(h, '?tab=thesis', '#thesis-run');
  const path = await import('node:path');

  await check('Thesis 1: Run (quick look) draws the twelve figures 6.1-6.12 on canvas, each captioned and with its numbers', async () => {
    await page.selectOption('#thesis-passes', 'quick');
    await page.click('#thesis-run');
    await page.waitForSelector('#thesis-progress', { timeout: 10000 });
    await page.waitForSelector('#thesis-figures:not([hidden])', { timeout: 240000 });
    const err = await page.locator('.screen.thesis .error').count();
    assert(err === 0, `error: ${err && (await page.locator('.screen.thesis .error').innerText())}`);
    for (let i = 1; i <= 12; i++) {
      const px = await colouredPixels(page, `thesis-fig-6-${i}`);
      assert(px > 300, `figure 6.${i}: ${px} coloured pixels`);
      const text = await page.locator(`#thesis-fig-6-${i}-text`).innerText();
      assert(text.includes(`Figure 6.${i},`) && /RMS difference/.test(text), `figure 6.${i} text: ${text}`);
    }
    // 6.1: the improved fit brings the magnetometer x to the 20 dB noise, raw is tens of uT off.
    const t1 = await page.locator('#thesis-fig-6-1-text').innerText();
    const raw = num(t1.split('raw')[1]);
    const imp = num(t1.split('improved (ellipsoid fit)')[1]);
    assert(raw > 8 && imp < 4, `6.1: raw ${raw} uT, improved ${imp} uT (${t1})`);
    await page.setViewportSize({ width: 1400, height: 1000 });
    await page.screenshot({ path: path.join(h.OUT, 'thesis-1400.png'), fullPage: false });
    await page.setViewportSize({ width: 390, height: 844 });
    await page.screenshot({ path: path.join(h.OUT, 'thesis-390.png'), fullPage: false });
    const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    assert(overflow <= 1, `the page is ${overflow} px wider than the 390 px phone`);
    return `12 figures drawn; 6.1 raw ${raw} uT, improved ${imp} uT RMS from the ideal`;
  });

  await check('Thesis 2 (issue 18 item 11): each experiment 6.3.1-6.3.3 shows its entry table (truth, printed, thesis run, improved; units), from the run itself; at 390 px the table scrolls inside its box', async () => {
    // Still at 390 px from Thesis 1.
    const ids = ['thesis-table-6-3-1', 'thesis-table-6-3-2', 'thesis-table-6-3-3'];
    const got = {};
    for (const id of ids) {
      const t = page.locator(`#${id}`);
      await t.waitFor({ timeout: 5000 });
      const rows = await t.locator('tbody tr').count();
      const heads = await t.locator('thead th').allInnerTexts();
      assert(rows === 12, `${id}: ${rows} rows`);
      assert(/^truth/.test(heads[1]) && /thesis printed/.test(heads[2]) && heads.some((h) => /^improved/.test(h)), `${id}: ${heads.join(' | ')}`);
      got[id] = { heads, cells: await t.locator('tbody tr').evaluateAll((trs) => trs.map((tr) => [...tr.children].map((c) => c.textContent))) };
    }
    // The run's own numbers: truth as simulated, the improved fits near it (the doc's digits are not pasted in).
    const m = got['thesis-table-6-3-1'].cells;
    const col = (id, re) => got[id].heads.findIndex((h) => re.test(h));
    const mi = col('thesis-table-6-3-1', /^improved/);
    assert(m[0][0] === 'K,x' && m[0][1] === '1.376' && m[11][0] === 'bias_m,z' && m[11][1] === '-50.300', JSON.stringify(m[0]) + JSON.stringify(m[11]));
    assert(Math.abs(Number(m[0][mi]) - 1.376) < 0.01 && Math.abs(Number(m[11][mi]) + 50.3) < 0.2, `improved K,x ${m[0][mi]}, bias_m,z ${m[11][mi]}`);
    // Quick look: the thesis EKF ran 30 passes, not the doc's 300; its column is this run's.
    const g = got['thesis-table-6-3-2'];
    assert(g.heads.some((h) => /bias_g in deg\/s/.test(h)) && g.heads.some((h) => /thesis EKF[\s\S]*bias_g in uT/.test(h)), g.heads.join(' | '));
    const a = got['thesis-table-6-3-3'];
    const six = col('thesis-table-6-3-3', /thesis PSO, 6 poses/);
    assert(a.cells.every((r) => r[six] === '-'), 'the 6-pose PSO column is not empty');
    assert(/needs at least 9/.test(await page.locator('.screen.thesis .table-why').first().innerText()), 'no reason for the empty column');
    const ai = col('thesis-table-6-3-3', /^improved/);
    assert(Math.abs(Number(a.cells[0][ai]) - 1.76) < 0.01, `improved T,x ${a.cells[0][ai]}`);
    // 390 px: the page does not scroll sideways, the table's box does.
    const fit = await page.evaluate(() => {
      const box = document.querySelector('#thesis-table-6-3-1').parentElement;
      return { page: document.documentElement.scrollWidth - window.innerWidth, box: box.clientWidth, inner: box.scrollWidth,
        overflow: getComputedStyle(box).overflowX, right: box.getBoundingClientRect().right, vw: window.innerWidth };
    });
    assert(fit.page <= 1 && fit.right <= fit.vw + 0.5, `at 390 px: ${JSON.stringify(fit)}`);
    assert(fit.overflow === 'auto' && fit.inner > fit.box, `the table box does not scroll: ${JSON.stringify(fit)}`);
    await page.locator('#thesis-table-6-3-1').scrollIntoViewIfNeeded();
    await page.screenshot({ path: path.join(h.OUT, 'thesis-table-390.png'), fullPage: false });
    // Desktop: the whole table is visible without scrolling.
    await page.setViewportSize({ width: 1280, height: 800 });
    await page.waitForTimeout(200);
    const wide = await page.evaluate(() => {
      const box = document.querySelector('#thesis-table-6-3-1').parentElement;
      return { box: box.clientWidth, inner: box.scrollWidth };
    });
    assert(wide.inner <= wide.box + 1, `at 1280 px the table scrolls: ${JSON.stringify(wide)}`);
    return `3 tables of 12 rows; 6.3.1 improved K,x ${m[0][mi]} (truth 1.376); 6.3.3 improved T,x ${a.cells[0][ai]}; 390 px: box ${fit.box} px holds ${fit.inner} px`;
  });
  await page.close();
}
