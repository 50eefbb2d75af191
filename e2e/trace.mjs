// Trace of the Live screen (the frame-time benchmark's setup) with the Chrome DevTools Protocol tracer:
// where the renderer's main thread spends its time (script, paint, layout, canvas raster...), by trace event
// name, over SECONDS_MEASURED s (default 4). Complements profile.mjs, which only sees script.
import { withLivePage } from './live-page.mjs';

const SECONDS = Number(process.env.SECONDS_MEASURED || 4);

await withLivePage(async (page) => {
  const cdp = await page.context().newCDPSession(page);
  const events = [];
  cdp.on('Tracing.dataCollected', (d) => events.push(...d.value));
  const done = new Promise((r) => cdp.once('Tracing.tracingComplete', r));
  await cdp.send('Tracing.start', {
    categories: 'devtools.timeline,disabled-by-default-devtools.timeline,toplevel,blink,cc,gpu,skia',
    transferMode: 'ReportEvents',
  });
  await page.waitForTimeout(SECONDS * 1000);
  await cdp.send('Tracing.end');
  await done;
  const threads = new Map();
  for (const e of events) if (e.ph === 'M' && e.name === 'thread_name') threads.set(`${e.pid}:${e.tid}`, e.args.name);
  const byThread = new Map();
  for (const e of events) {
    if (e.ph !== 'X' || e.dur === undefined) continue;
    const th = threads.get(`${e.pid}:${e.tid}`) || `${e.pid}:${e.tid}`;
    if (!byThread.has(th)) byThread.set(th, new Map());
    const m = byThread.get(th);
    const k = e.name;
    const v = m.get(k) || { total: 0, n: 0 };
    v.total += e.dur / 1000;
    v.n += 1;
    m.set(k, v);
  }
  for (const [th, m] of byThread) {
    const rows = [...m.entries()].sort((a, b) => b[1].total - a[1].total).slice(0, Number(process.env.ROWS || 18));
    if (!rows.length || rows[0][1].total < 20) continue;
    console.log(`\n## thread ${th} (${SECONDS} s; inclusive ms, events nest)`);
    console.log('| event | total ms | count | mean ms |');
    console.log('|---|---:|---:|---:|');
    for (const [k, v] of rows) console.log(`| ${k} | ${v.total.toFixed(1)} | ${v.n} | ${(v.total / v.n).toFixed(3)} |`);
  }
});
