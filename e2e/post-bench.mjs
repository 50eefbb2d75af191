// Benchmark of handing a big job to the worker: imports a SAMPLES-sample recording (default 20000, 1 kHz,
// stop-and-go along x) as a file, opens the Position screen and tracks it (ZUPT, in the worker) RUNS times
// (default 3). Prints, per step, the main-thread time the page's performance measures recorded
// (imu-lab:job-build = recording to job data, imu-lab:job-post = JSON encoding + postMessage,
// imu-lab:job-read = decoding the largest worker message), the longest main-thread task seen while the job
// ran (PerformanceObserver "longtask", > 50 ms) and the time from the click to the result.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { serve } from './serve.mjs';
import { launch } from './browser.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const DIST = path.resolve(process.env.DIST || path.join(here, '..', 'dist'));
const SAMPLES = Number(process.env.SAMPLES || 20000);
const RUNS = Number(process.env.RUNS || 3);
const TMP = path.resolve(path.join(here, '..', 'test-output', 'post-bench'));

// Still 2 s, then 2 s of one sine period of acceleration along x (the board moves and stops), repeated;
// gravity on +z (specific force), a fixed field, small deterministic noise.
function recordingCsv(n) {
  let seed = 12345;
  const noise = (s) => {
    seed = (seed * 1103515245 + 12345) % 2147483648;
    return (seed / 2147483648 - 0.5) * 2 * s;
  };
  const lines = ['t_s,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z,mag_x,mag_y,mag_z,temp_c'];
  for (let i = 0; i < n; i++) {
    const t = i / 1000;
    const ph = t % 4;
    const ax = ph >= 2 ? 0.6 * Math.sin(Math.PI * (ph - 2)) : 0;
    const v = [
      t, ax + noise(0.02), noise(0.02), 9.80665 + noise(0.02),
      noise(0.002), noise(0.002), noise(0.002),
      20 + noise(0.3), noise(0.3), -45 + noise(0.3), 25,
    ];
    lines.push(v.map((x) => x.toFixed(6)).join(','));
  }
  return lines.join('\n') + '\n';
}

function median(a) {
  const s = [...a].sort((x, y) => x - y);
  return s.length ? s[Math.floor(s.length / 2)] : NaN;
}

fs.mkdirSync(TMP, { recursive: true });
const file = path.join(TMP, `recording-${SAMPLES}.csv`);
fs.writeFileSync(file, recordingCsv(SAMPLES));

const server = await serve(DIST);
const browser = await launch();
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  await page.goto(server.url, { waitUntil: 'load' });
  await page.waitForSelector('#source-kind', { timeout: 30000 });
  await page.selectOption('#source-kind', 'file');
  await page.setInputFiles('#recording-import', file);
  await page.waitForFunction(() => /file:/.test(document.querySelector('#source-name')?.innerText || ''), null, {
    timeout: 30000,
  });
  await page.click('#tab-position');
  const rows = { build: [], post: [], read: [], longest: [], total: [] };
  for (let run = 0; run < RUNS; run++) {
    const r = await page.evaluate(async () => {
      performance.clearMeasures();
      let longest = 0;
      const obs = new PerformanceObserver((l) => {
        for (const e of l.getEntries()) longest = Math.max(longest, e.duration);
      });
      obs.observe({ entryTypes: ['longtask'] });
      const t0 = performance.now();
      document.querySelector('#position-compute').click();
      await new Promise((resolve) => {
        const poll = () => {
          if (!document.querySelector('#position-progress') && document.querySelector('#position-summary-line, .position [role=alert]')) {
            resolve();
          } else {
            setTimeout(poll, 5);
          }
        };
        setTimeout(poll, 5);
      });
      const total = performance.now() - t0;
      await new Promise((r) => setTimeout(r, 100));
      obs.disconnect();
      const m = (name) => performance.getEntriesByName(name, 'measure').map((e) => e.duration);
      const err = document.querySelector('.position [role=alert]')?.innerText;
      return { build: m('imu-lab:job-build'), post: m('imu-lab:job-post'), read: m('imu-lab:job-read'), longest, total, err };
    });
    if (r.err) throw new Error(`the track failed: ${r.err}`);
    rows.build.push(Math.max(0, ...r.build));
    rows.post.push(Math.max(0, ...r.post));
    rows.read.push(Math.max(0, ...r.read));
    rows.longest.push(r.longest);
    rows.total.push(r.total);
  }
  console.log(`Position screen, ZUPT track of a ${SAMPLES}-sample recording in the worker, ${RUNS} runs`);
  console.log('| main-thread step | median ms | max ms |');
  console.log('|---|---:|---:|');
  const line = (name, a) => console.log(`| ${name} | ${median(a).toFixed(1)} | ${Math.max(...a).toFixed(1)} |`);
  line('recording -> job data (imu-lab:job-build)', rows.build);
  line('encode + postMessage (imu-lab:job-post)', rows.post);
  line('decode the result message (imu-lab:job-read)', rows.read);
  line('longest main-thread task while the job ran (0 = none > 50 ms)', rows.longest);
  line('click to result shown (worker time included)', rows.total);
  if (process.env.VERBOSE) console.log(JSON.stringify(rows));
} finally {
  await browser.close();
  await server.close();
}
