// Frame-time benchmark of the Live screen: the simulated board at RATE Hz (default 1000), all four plots
// visible, measured for SECONDS_MEASURED (default 10) after a warm-up; EXTRA appends URL parameters (e.g. "&rate=200").
//
// Frame time = from the frame's requestAnimationFrame timestamp to a task posted from inside the frame (it runs
// after the frame's rAF callbacks, the effects they trigger, style, layout and paint): the main-thread work of
// that frame. Also reported: the interval between frames, and long tasks (> 50 ms) seen by PerformanceObserver.
import { RATE, withLivePage } from './live-page.mjs';

const SECONDS = Number(process.env.SECONDS_MEASURED || 10);

function pct(sorted, p) {
  if (!sorted.length) return NaN;
  return sorted[Math.min(sorted.length - 1, Math.floor((p / 100) * sorted.length))];
}

await withLivePage(async (page) => {
  const r = await page.evaluate(async (seconds) => {
    const work = [];
    const interval = [];
    let longTasks = 0;
    try {
      new PerformanceObserver((l) => (longTasks += l.getEntries().length)).observe({ entryTypes: ['longtask'] });
    } catch (_) {
      longTasks = -1;
    }
    const ch = new MessageChannel();
    let pendingTs = null;
    ch.port1.onmessage = () => {
      if (pendingTs !== null) work.push(performance.now() - pendingTs);
      pendingTs = null;
    };
    let last = null;
    const end = performance.now() + seconds * 1000;
    await new Promise((resolve) => {
      const frame = (ts) => {
        if (last !== null) interval.push(ts - last);
        last = ts;
        pendingTs = ts;
        ch.port2.postMessage(0);
        if (performance.now() < end) requestAnimationFrame(frame);
        else setTimeout(resolve, 50);
      };
      requestAnimationFrame(frame);
    });
    const frames = Number((document.querySelector('#live-stats')?.innerText.match(/frames\s+(\d+)/) || [])[1]);
    const rate = Number((document.querySelector('#live-stats')?.innerText.match(/(\d+)\s*Hz/) || [])[1]);
    return { work, interval, longTasks, frames, rate };
  }, SECONDS);
  const w = [...r.work].sort((a, b) => a - b);
  const iv = [...r.interval].sort((a, b) => a - b);
  const p95 = pct(w, 95);
  console.log(`Live screen, simulated board at ${RATE} Hz (shown rate ${r.rate} Hz, ${r.frames} frames decoded), 4 plots, ${SECONDS} s`);
  console.log('| metric | p50 ms | p95 ms | max ms | frames |');
  console.log('|---|---:|---:|---:|---:|');
  console.log(`| main-thread frame time | ${pct(w, 50).toFixed(2)} | ${p95.toFixed(2)} | ${w[w.length - 1].toFixed(2)} | ${w.length} |`);
  console.log(`| frame interval | ${pct(iv, 50).toFixed(2)} | ${pct(iv, 95).toFixed(2)} | ${iv[iv.length - 1].toFixed(2)} | ${iv.length} |`);
  console.log(`long tasks (> 50 ms): ${r.longTasks}`);
  console.log(`goal p95 frame time < 8 ms: ${p95 < 8 ? 'met' : 'NOT met'}`);
});
