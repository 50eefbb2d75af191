// The Live screen as the benchmark and diagnostics scripts measure it: the release build (DIST, default
// ../dist) served on 127.0.0.1, the simulated board at RATE Hz (default 1000) tumbling, all four plots
// visible, after a 3 s warm-up. EXTRA appends URL parameters (e.g. "&rate=200"); DPR sets the device pixel ratio.
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { serve } from './serve.mjs';
import { launch } from './browser.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));

export const RATE = Number(process.env.RATE || 1000);

// Runs `measure(page)` on the warmed-up Live screen, then closes the browser and the server.
export async function withLivePage(measure) {
  const dist = path.resolve(process.env.DIST || path.join(here, '..', 'dist'));
  const server = await serve(dist);
  const browser = await launch();
  try {
    // DPR: the display's device pixels per CSS pixel (default 1); the plots draw at their size times it.
    const page = await browser.newPage({ viewport: { width: 1400, height: 1000 }, deviceScaleFactor: Number(process.env.DPR || 1) });
    await page.goto(`${server.url}?rate=${RATE}&motion=tumble${process.env.EXTRA || ''}`, { waitUntil: 'load' });
    await page.waitForSelector('#live-acc', { timeout: 30000 });
    await page.waitForTimeout(3000);
    return await measure(page);
  } finally {
    await browser.close();
    await server.close();
  }
}
