// End-to-end checks of the page against the emulated board (issue 17 item 4): the release firmware ELF runs in
// the emulator (firmware/emu/run.py) for each scenario during the test, its UART bytes are played into a fake
// Web Serial port in real time, and the page must show what a user with that board would need: on Connect the
// board's config sentence, the rate and the values of the moving board (checked against the emulator's model);
// for each fault scenario the board's sentence, saying what to do. Streams and truths go to test-output/emu/.
// Called by e2e.mjs with its harness: { check, assert, waitFor, browser, server, OUT, ... }.
import path from 'node:path';
import { ensureElf, runScenarios, firstConfig, frameCounts, emulatedPortScript, statusStream, ROOT } from './emulated-board.mjs';

const EMU_OUT = path.join(ROOT, 'test-output', 'emu');
const HAPPY_S = 5;
const FAULT_S = 3;
const G = 9.80665;

async function statText(page) {
  return page.locator('#live-stats').innerText();
}

async function statNumber(page, label) {
  const m = (await statText(page)).match(new RegExp(`${label}\\s+(\\d+)`));
  return m ? Number(m[1]) : NaN;
}

// A fresh context and page whose navigator.serial plays `bytes`, connected: Web Serial chosen, Connect pressed.
async function connectEmulated(h, bytes, { viewport = { width: 1280, height: 900 } } = {}) {
  const cfg = firstConfig(bytes);
  const baud = cfg ? cfg.baud : 115200;
  const context = await h.browser.newContext({ viewport });
  await context.addInitScript(emulatedPortScript, {
    b64: Buffer.from(bytes).toString('base64'),
    bytesPerSec: baud / 10,
    chunkMs: 20,
  });
  const page = await context.newPage();
  const consoleLines = [];
  page.on('console', (m) => consoleLines.push(`${m.type()}: ${m.text()}`));
  page.on('pageerror', (e) => consoleLines.push(`pageerror: ${e}`));
  await page.goto(h.server.url, { waitUntil: 'load' });
  await page.waitForSelector('#tab-live', { timeout: 30000 });
  await page.click('#tab-live');
  await page.selectOption('#source-kind', 'serial');
  await page.selectOption('#serial-baud', String(baud));
  await page.click('#serial-connect');
  await h.waitFor(() => page.evaluate(() => window.__emuPort.opens > 0), 5000, 'the port opened');
  return { context, page, consoleLines };
}

// "Accelerometer (m/s^2), last 10 s: x from -4.9 to 4.9, now 0.1; y ..." -> { x: { lo, hi, now }, ... }.
function parseAlt(text) {
  const out = {};
  for (const m of text.matchAll(/(\w+) from (\S+) to (\S+), now ([^;]+)/g)) {
    out[m[1]] = { lo: Number(m[2]), hi: Number(m[3]), now: Number(m[4]) };
  }
  return out;
}

// The alt text rounds to three significant digits.
const shown = (v) => Math.max(Math.abs(v) * 0.006, 0.0006);

// Per axis, the model's range over all its samples (what the page may show at most) and over the samples
// certainly streamed before the page's last alt-text update (what it must show at least).
function truthRanges(samples, cols, scale, tInner) {
  const all = cols.map(() => ({ lo: Infinity, hi: -Infinity }));
  const inner = cols.map(() => ({ lo: Infinity, hi: -Infinity }));
  for (const s of samples) {
    cols.forEach((c, k) => {
      const v = scale(s[c]);
      all[k].lo = Math.min(all[k].lo, v);
      all[k].hi = Math.max(all[k].hi, v);
      if (s[1] >= tInner[0] && s[1] <= tInner[1]) {
        inner[k].lo = Math.min(inner[k].lo, v);
        inner[k].hi = Math.max(inner[k].hi, v);
      }
    });
  }
  return { all, inner };
}

// Asserts model(all) <= page <= model(inner) at both ends of each axis, within the rounding and one LSB.
function assertSandwich(assert, name, page, axes, r, lsb) {
  const parts = [];
  axes.forEach((a, k) => {
    const p = page[a];
    assert(p, `${name}: no ${a} in the plot's text`);
    const tlo = shown(p.lo) + lsb;
    const thi = shown(p.hi) + lsb;
    assert(p.lo >= r.all[k].lo - tlo && p.lo <= r.inner[k].lo + tlo,
      `${name} ${a} min ${p.lo}: the model's is ${r.inner[k].lo.toFixed(4)} (all samples ${r.all[k].lo.toFixed(4)})`);
    assert(p.hi <= r.all[k].hi + thi && p.hi >= r.inner[k].hi - thi,
      `${name} ${a} max ${p.hi}: the model's is ${r.inner[k].hi.toFixed(4)} (all samples ${r.all[k].hi.toFixed(4)})`);
    parts.push(`${a} ${p.lo}..${p.hi}`);
  });
  return `${name} ${parts.join(' ')}`;
}

// A full-page screenshot of this check's own page in OUT (h.shot takes the suite's first page).
function shoot(h, page, name) {
  return page.screenshot({ path: path.join(h.OUT, `${name}.png`), fullPage: true });
}

async function messages(page) {
  return page.locator('#board-messages').innerText();
}

export async function runBoardChecks(h) {
  const { check, assert, waitFor } = h;
  let streams = null;

  await check('board: the release firmware runs in the emulator for each scenario', async () => {
    const elf = ensureElf();
    const t0 = Date.now();
    const happy = await runScenarios(EMU_OUT, ['all'], HAPPY_S);
    const faults = await runScenarios(EMU_OUT, ['no-ak8963', 'no-bmp280', 'whoami-0x70', 'no-data-ready'], FAULT_S);
    streams = { ...happy, ...faults };
    for (const [name, r] of Object.entries(streams)) {
      assert(r.bytes.length > 0, `${name}: the firmware sent no byte (${r.line})`);
      assert(!r.truth.fault, `${name}: the emulated CPU faulted: ${r.truth.fault}`);
    }
    const ran = Object.values(streams).filter((r) => r.ran).length;
    return `ELF ${elf}; ${ran} run, ${Object.keys(streams).length - ran} cached, ${Date.now() - t0} ms; all: ${streams.all.line}`;
  });
  if (!streams) return;

  await check('board: Connect -> Live shows the emulated board\'s config sentence, 333 Hz and its moving values', async () => {
    const s = streams.all;
    const cfg = firstConfig(s.bytes);
    assert(cfg, 'the emulated board sent no config frame');
    const counts = frameCounts(s.bytes);
    const { context, page } = await connectEmulated(h, s.bytes);
    try {
      // The firmware streams the widest ranges (BoardSettings::for_baud, firmware 0.3.0): +-16 g, +-2000 deg/s.
      assert(cfg.accelCode === 3 && cfg.gyroCode === 3, `range codes ${cfg.accelCode} / ${cfg.gyroCode}, not the widest (3 / 3)`);
      const want = `connected at ${cfg.baud} baud: firmware ${cfg.firmware} (protocol ${cfg.protocol}): ${cfg.rateHz} Hz, `
        + 'accelerometer +-16 g, gyrometer +-2000 deg/s';
      await waitFor(async () => (await page.locator('#serial-state').innerText()).startsWith(want), 10000, want);
      const sentence = await page.locator('#serial-state').innerText();
      assert(sentence.endsWith(`${cfg.baud} baud; sensors: MPU-9250, AK8963, BMP280`), `config sentence: ${sentence}`);
      assert(cfg.rateHz === 333 && cfg.baud === 115200, `the firmware says ${cfg.rateHz} Hz at ${cfg.baud} baud`);
      // The rate over the last 256 samples (board time), once they have come: the MPU-9250's own clock, which
      // the model runs off nominal (truth.mpu9250.clock_error), as a real chip's is.
      await waitFor(async () => (await statNumber(page, 'frames')) > 300, 10000, '300 frames');
      const rate = Number(((await statText(page)).match(/(\d+)\s*Hz/) || [])[1]);
      const mpuRate = (1000 / 3) * (1 + s.truth.mpu9250.clock_error);
      assert(Math.abs(rate - mpuRate) <= 1, `rate ${rate} Hz, the model's MPU-9250 samples at ${mpuRate.toFixed(2)} Hz`);
      assert(/streaming/.test(await page.locator('#live-link-state').innerText()), 'the link is not said to stream');
      // The whole stream played, then the plots' text (updated once a second while data comes).
      await waitFor(() => page.evaluate(() => window.__emuPort.sent === window.__emuPort.total), (HAPPY_S + 5) * 1000, 'the stream played');
      await page.waitForTimeout(1500);
      const frames = await statNumber(page, 'frames');
      assert(frames === counts.data, `the page counted ${frames} data frames, the stream holds ${counts.data}`);
      for (const bad of ['dropped', 'CRC errors', 'resyncs']) {
        assert((await statNumber(page, bad)) === 0, `${bad}: ${await statNumber(page, bad)}`);
      }
      const samples = s.truth.mpu9250.samples; // [index, t_s, ax, ay, az, temp, gx, gy, gz] in counts
      const tEnd = s.truth.seconds;
      const tStart = s.truth.uart.first_byte_s + 0.3;
      const inner = [tStart, tEnd - 2.0];
      const acc = parseAlt(await page.locator('#live-acc').getAttribute('aria-label'));
      const gyr = parseAlt(await page.locator('#live-gyr').getAttribute('aria-label'));
      const tmp = parseAlt(await page.locator('#live-temp').getAttribute('aria-label'));
      const mag = await page.locator('#live-mag').getAttribute('aria-label');
      // LSB per g and per deg/s at the config's ranges (halving per step, as the decoder and the emulator's MPU-9250).
      const accLsb = 16384 / 2 ** cfg.accelCode;
      const gyrLsb = 131 / 2 ** cfg.gyroCode;
      const details = [
        assertSandwich(assert, 'acc m/s^2', acc, ['x', 'y', 'z'], truthRanges(samples, [2, 3, 4], (c) => (c / accLsb) * G, inner), G / accLsb),
        assertSandwich(assert, 'gyr rad/s', gyr, ['x', 'y', 'z'],
          truthRanges(samples, [6, 7, 8], (c) => ((c / gyrLsb) * Math.PI) / 180, inner), Math.PI / 180 / gyrLsb),
        assertSandwich(assert, 'temp degC', tmp, ['T'], truthRanges(samples, [5], (c) => c / 333.87 + 21, inner), 1 / 333.87),
      ];
      // The moving board: the gyro's z swings +-200 deg/s and |a| stays near 1 g.
      assert(gyr.z.hi > 3.0 && gyr.z.lo < -3.0, `gyro z ${gyr.z.lo}..${gyr.z.hi} rad/s: the board is not seen moving`);
      const aNow = Math.hypot(acc.x.now, acc.y.now, acc.z.now);
      assert(aNow > 0.5 * G && aNow < 1.6 * G, `|a| now ${aNow.toFixed(2)} m/s^2`);
      assert(!/no data yet/.test(mag), `magnetometer: ${mag}`);
      await shoot(h, page, 'board-emulated-live');
      // The port went silent after the last byte (a board that hung): the page says so and what to do.
      await waitFor(async () => /^no data for \d+ s: the board stopped sending/.test(await page.locator('#live-link-state').innerText()),
        6000, 'the silence said');
      return `${sentence.slice(0, 60)}...; ${rate} Hz, ${frames} frames; ${details.join('; ')}`;
    } finally {
      await context.close();
    }
  });

  // Each fault: what the stream says (so a firmware change is told from a page bug), then what the page shows.
  const faults = [
    {
      scenario: 'no-ak8963',
      code: 3,
      streams: true,
      page: ['AK8963 magnetometer not found behind the MPU-9250 bypass', 'streaming without magnetometer'],
      state: '(missing: AK8963)',
    },
    {
      scenario: 'no-bmp280',
      code: 5,
      streams: true,
      page: ['BMP280 not found at 0x76 or 0x77', 'streaming without pressure'],
      state: '(missing: BMP280)',
    },
    {
      scenario: 'whoami-0x70',
      code: 2,
      streams: false,
      page: ['A device answered at the MPU-9250 address with an unexpected WHO_AM_I', '(id read 0x70 at address 0x68: an MPU-6500'],
      state: 'the board sends no samples. It says: A device answered at the MPU-9250 address with an unexpected WHO_AM_I',
    },
    {
      scenario: 'no-data-ready',
      code: 7,
      streams: false,
      page: ['answers but delivered no sample for 200 ms', 'unplug the board for a few seconds'],
      state: 'the board sends no samples. It says: The MPU-9250 at 0x68 answers but delivered no sample for 200 ms',
    },
  ];
  for (const f of faults) {
    await check(`board: ${f.scenario} shows the board's sentence on the page`, async () => {
      const s = streams[f.scenario];
      const counts = frameCounts(s.bytes);
      assert(counts.statuses.some(([c]) => c === f.code), `the stream has no status ${f.code}: ${JSON.stringify(counts.statuses)}`);
      assert(f.streams ? counts.data > 0 : counts.data === 0, `the stream has ${counts.data} data frames`);
      const { context, page } = await connectEmulated(h, s.bytes);
      try {
        for (const text of f.page) {
          await waitFor(async () => (await messages(page)).includes(text), (FAULT_S + 5) * 1000, `"${text}" in the messages`);
        }
        if (f.state) {
          await waitFor(async () => (await page.locator('#serial-state').innerText()).includes(f.state), 5000, `"${f.state}" beside Connect`);
        }
        const link = await page.locator('#live-link-state').innerText();
        if (f.streams) {
          await waitFor(async () => (await statNumber(page, 'frames')) > 100, 5000, 'frames > 100');
          assert(link === 'streaming' || (await page.locator('#live-link-state').innerText()) === 'streaming', `link state: ${link}`);
        } else {
          assert((await statNumber(page, 'frames')) === 0, 'frames counted from a board that sends none');
          assert(link === 'no samples yet', `link state "${link}" for a board that sends no samples`);
        }
        await shoot(h, page, `board-${f.scenario}`);
        const state = await page.locator('#serial-state').innerText();
        return `${counts.status} status frames, ${counts.data} data; beside Connect: ${state.slice(0, 110)}`;
      } finally {
        await context.close();
      }
    });
  }

  await check('board: a board without an MPU-9250 (status 1 only, from imu-wire frames) says what to check', async () => {
    // The emulator has no scenario without the MPU-9250: three status frames as the firmware sends them.
    const bytes = statusStream(1, 0, 0x68, 3);
    assert(frameCounts(bytes).status === 3, 'the frames do not decode');
    const { context, page } = await connectEmulated(h, bytes);
    try {
      const want = 'connected at 115200 baud, but the board sends no samples. It says: MPU-9250 not found on I2C0: '
        + 'check SDA/SCL wiring (PB3/PB2), 3.3 V and GND. Unplug the board, fix what it reports';
      await waitFor(async () => (await page.locator('#serial-state').innerText()).startsWith(want), 5000, want);
      await waitFor(async () => /MPU-9250 not found on I2C0.*\(3 times\)/.test(await messages(page)), 5000, 'the message, 3 times');
      assert((await page.locator('#live-link-state').innerText()) === 'no samples yet', 'the link is said to stream');
      return (await page.locator('#serial-state').innerText()).slice(0, 120);
    } finally {
      await context.close();
    }
  });

  await check('board: the Live screen at 390 px shows the fault sentence without horizontal scrolling', async () => {
    const s = streams['whoami-0x70'];
    const { context, page } = await connectEmulated(h, s.bytes, { viewport: { width: 390, height: 844 } });
    try {
      await waitFor(async () => /the board sends no samples/.test(await page.locator('#serial-state').innerText()), 8000, 'the fault sentence');
      const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
      assert(overflow <= 0, `the page is ${overflow} px wider than the phone`);
      const box = await page.locator('#serial-state').boundingBox();
      assert(box && box.x >= 0 && box.x + box.width <= 391, `the sentence box ${JSON.stringify(box)} is off screen`);
      await shoot(h, page, 'board-whoami-phone');
      return `sentence box ${Math.round(box.width)} x ${Math.round(box.height)} px`;
    } finally {
      await context.close();
    }
  });
}
