// CPU profile of the Live screen (the frame-time benchmark's setup): the simulated board at RATE Hz with all
// four plots visible, sampled by the Chrome DevTools Protocol profiler for SECONDS_MEASURED s (default 5);
// EXTRA appends URL parameters, TOP is the number of rows.
// Prints the functions with the most self time (JS and wasm, by name) and their share of the profiled time.
import { withLivePage } from './live-page.mjs';

const SECONDS = Number(process.env.SECONDS_MEASURED || 5);
const TOP = Number(process.env.TOP || 40);

await withLivePage(async (page) => {
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Profiler.enable');
  await cdp.send('Profiler.setSamplingInterval', { interval: 100 });
  await cdp.send('Profiler.start');
  await page.waitForTimeout(SECONDS * 1000);
  const { profile } = await cdp.send('Profiler.stop');
  const byId = new Map(profile.nodes.map((n) => [n.id, n]));
  const self = new Map();
  const dts = profile.timeDeltas;
  let total = 0;
  profile.samples.forEach((id, i) => {
    const dt = (dts[i + 1] ?? dts[i] ?? 0) / 1000;
    const n = byId.get(id);
    const name = n.callFrame.functionName || `(anonymous ${n.callFrame.url.split('/').pop()}:${n.callFrame.lineNumber})`;
    self.set(name, (self.get(name) || 0) + dt);
    total += dt;
  });
  const idle = (self.get('(idle)') || 0) + (self.get('(program)') || 0);
  console.log(`profiled ${total.toFixed(0)} ms, idle+program ${idle.toFixed(0)} ms, busy ${(total - idle).toFixed(0)} ms`);
  console.log('| function | self ms | % of busy |');
  console.log('|---|---:|---:|');
  [...self.entries()]
    .filter(([k]) => k !== '(idle)' && k !== '(program)')
    .sort((a, b) => b[1] - a[1])
    .slice(0, TOP)
    .forEach(([k, v]) => console.log(`| ${k.slice(0, 110)} | ${v.toFixed(1)} | ${((100 * v) / (total - idle)).toFixed(1)} |`));
});
