// The checks' harness shared by e2e.mjs (the whole suite) and run-one.mjs (one area): `check` prints one line
// per check and counts it, `assert` throws with a message, `waitFor` polls until a condition holds; `openSuite`
// serves DIST and opens the first page with its error log.

import fs from 'node:fs';
import path from 'node:path';
import { serve } from './serve.mjs';
import { launch } from './browser.mjs';

export const tally = { passed: 0, failed: 0, failures: [] };

export async function check(name, fn) {
  const t0 = Date.now();
  try {
    const detail = await fn();
    tally.passed++;
    console.log(`ok   ${name}${detail ? ` (${detail})` : ''} [${Date.now() - t0} ms]`);
    return true;
  } catch (e) {
    tally.failed++;
    tally.failures.push(name);
    console.log(`FAIL ${name}: ${e && e.message ? e.message.split('\n')[0] : e} [${Date.now() - t0} ms]`);
    return false;
  }
}

export function assert(cond, msg) {
  if (!cond) throw new Error(msg);
}

export async function waitFor(fn, timeoutMs, what) {
  const t0 = Date.now();
  let last;
  while (Date.now() - t0 < timeoutMs) {
    last = await fn();
    if (last) return last;
    await new Promise((r) => setTimeout(r, 200));
  }
  throw new Error(`timed out after ${timeoutMs} ms waiting for ${what} (last: ${JSON.stringify(last)})`);
}

// Serves DIST, launches Chromium and opens a desktop page whose uncaught errors, console errors and failed
// loads (a missing favicon aside) go to `pageErrors`; `shot(name)` saves a full-page screenshot in OUT.
export async function openSuite(DIST, OUT) {
  assert(fs.existsSync(path.join(DIST, 'index.html')), `no ${DIST}/index.html: run trunk build --release first`);
  const server = await serve(DIST);
  const browser = await launch();
  const context = await browser.newContext({ viewport: { width: 1400, height: 1000 }, acceptDownloads: true });
  const page = await context.newPage();
  const pageErrors = [];
  watchErrors(page, pageErrors);
  page.on('response', (r) => {
    if (r.status() >= 400 && !/\/favicon\.ico$/.test(r.url())) pageErrors.push(`${r.status()} ${r.url()}`);
  });
  const shot = (name) => page.screenshot({ path: path.join(OUT, `${name}.png`), fullPage: true });
  return { server, browser, context, page, pageErrors, shot };
}

// Uncaught errors and console errors of `page` go to `pageErrors` (failed loads are judged by their URL).
export function watchErrors(page, pageErrors) {
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => {
    if (m.type() === 'error' && !/^Failed to load resource/.test(m.text())) pageErrors.push(m.text());
  });
}

// An area's own page in the suite's context: errors watched, opened at `query` (e.g. '?tab=calibrate'),
// ready when `selector` shows.
export async function openPage(h, query, selector) {
  const page = await h.context.newPage();
  watchErrors(page, h.pageErrors);
  await page.goto(`${h.server.url}${query}`, { waitUntil: 'load' });
  await page.waitForSelector(selector, { timeout: 30000 });
  return page;
}

// Whether `selector` fits a 390x844 phone viewport (its right edge inside, no horizontal scroll); the viewport
// is put back afterwards. Returns the measurement for the assertion's message.
export async function fitsPhone(page, selector) {
  const wide = page.viewportSize();
  await page.setViewportSize({ width: 390, height: 844 });
  await page.waitForTimeout(300);
  const fit = await page.evaluate((sel) => {
    const r = document.querySelector(sel).getBoundingClientRect();
    return { right: r.right, height: r.height, scroll: document.documentElement.scrollWidth, inner: window.innerWidth };
  }, selector);
  await page.setViewportSize(wide);
  return { ok: fit.right <= fit.inner + 0.5 && fit.scroll <= fit.inner, fit };
}
