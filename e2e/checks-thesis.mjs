// End-to-end checks of the "Thesis ch. 6" screen (issue 11 part 2): the figures 6.1-6.12 from the
// reproduction's runs, computed in the worker and drawn on canvas.
// Called by e2e.mjs with its harness: { check, assert, waitFor, browser, context, page, shot, OUT, TMP, DIST, server, pageErrors }.

import { colouredPixels } from './browser.mjs';

const num = (text) => Number((String(text).match(/-?\d+(\.\d+)?/) || [NaN])[0]);

export async function runThesisChecks(h) {
  const { check, assert, context, server, pageErrors } = h;
  const page = await context.newPage();
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  const path = await import('node:path');
  await page.goto(`${server.url}?tab=thesis`, { waitUntil: 'load' });
  await page.waitForSelector('#thesis-run', { timeout: 30000 });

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
  await page.close();
}
