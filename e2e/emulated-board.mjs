// The emulated board for the end-to-end checks: runs the release firmware ELF in the emulator
// (firmware/emu/run.py) for a scenario, reads its UART bytes and the model's truth, and installs a fake
// `navigator.serial` whose one port plays those bytes paced in real time (a chunk every 20 ms at the link's
// byte rate, baud / 10 for 8N1), as a USB CDC port delivers what the board sends.
import fs from 'node:fs';
import path from 'node:path';
import { spawn, spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
export const ROOT = path.resolve(here, '..');
export const ELF = path.join(ROOT, 'firmware', 'target', 'thumbv7em-none-eabihf', 'release', 'imu-lab-firmware');
const EMU = path.join(ROOT, 'firmware', 'emu');

// Newest modification time of the emulator's Python files, ms.
function emulatorMtime() {
  let newest = 0;
  const walk = (dir) => {
    for (const e of fs.readdirSync(dir, { withFileTypes: true })) {
      const p = path.join(dir, e.name);
      if (e.isDirectory()) walk(p);
      else if (e.name.endsWith('.py')) newest = Math.max(newest, fs.statSync(p).mtimeMs);
    }
  };
  walk(EMU);
  return newest;
}

// Builds the release ELF if it is missing (the very file a user flashes).
export function ensureElf() {
  if (fs.existsSync(ELF)) return 'present';
  const r = spawnSync('cargo', ['build', '--release'], { cwd: path.join(ROOT, 'firmware'), stdio: 'inherit' });
  if (r.status !== 0 || !fs.existsSync(ELF)) {
    throw new Error(`the firmware did not build (cd firmware && cargo build --release exited ${r.status})`);
  }
  return 'built';
}

// Runs one scenario for `seconds` emulated seconds into OUTDIR/<scenario>.bin and .json, unless those are
// newer than the ELF and the emulator; resolves to { scenario, bytes, truth, ran, line }.
export function runScenario(outDir, scenario, seconds, mode = 'keep') {
  fs.mkdirSync(outDir, { recursive: true });
  const bin = path.join(outDir, `${scenario}-${mode}.bin`);
  const json = path.join(outDir, `${scenario}-${mode}.json`);
  const newest = Math.max(fs.statSync(ELF).mtimeMs, emulatorMtime());
  const fresh = (p) => fs.existsSync(p) && fs.statSync(p).mtimeMs > newest;
  const load = (ran, line) => {
    const truth = JSON.parse(fs.readFileSync(json, 'utf8'));
    if (truth.seconds < seconds) return null;
    return { scenario, bytes: fs.readFileSync(bin), truth, ran, line };
  };
  if (fresh(bin) && fresh(json)) {
    const cached = load(false, 'cached');
    if (cached) return Promise.resolve(cached);
  }
  return new Promise((resolve, reject) => {
    const args = [path.join(EMU, 'run.py'), '--elf', ELF, '--scenario', scenario, '--mode', mode,
      '--seconds', String(seconds), '--out-stream', bin, '--out-truth', json];
    const p = spawn('python3', args, { cwd: ROOT });
    let err = '';
    p.stderr.on('data', (d) => (err += d));
    p.on('error', reject);
    p.on('close', (code) => {
      if (code !== 0) reject(new Error(`run.py --scenario ${scenario} exited ${code}: ${err.trim().slice(-300)}`));
      else resolve(load(true, err.trim().split('\n').pop()));
    });
  });
}

// Runs the scenarios two at a time (the machine's cores); resolves to { name: result }.
export async function runScenarios(outDir, scenarios, seconds) {
  const out = {};
  const queue = [...scenarios];
  const worker = async () => {
    while (queue.length) {
      const s = queue.shift();
      out[s] = await runScenario(outDir, s, seconds);
    }
  };
  await Promise.all([worker(), worker()]);
  return out;
}

// CRC-16/IBM-3740 (docs/protocol.md): poly 0x1021, init 0xFFFF.
function crc16(bytes) {
  let c = 0xffff;
  for (const b of bytes) {
    c ^= b << 8;
    for (let i = 0; i < 8; i++) c = c & 0x8000 ? ((c << 1) ^ 0x1021) & 0xffff : (c << 1) & 0xffff;
  }
  return c;
}

// `n` status frames (docs/protocol.md: type 0x03, payload code, arg, addr, sensors), one a second as the
// firmware sends a fatal one: for a board the emulator has no scenario of (no MPU-9250 on the bus at all).
export function statusStream(code, arg, addr, n) {
  const out = [];
  for (let seq = 0; seq < n; seq++) {
    const body = [0x03, 4, seq & 0xff, seq >> 8, code, arg, addr, 0];
    const c = crc16(body);
    out.push(0xa5, 0x5a, ...body, c & 0xff, c >> 8);
  }
  return Buffer.from(out);
}

// The frames of a clean stream (docs/protocol.md: A5 5A type len seq16 payload crc16), CRC-checked:
// [{ type, seq, payload }]. Bytes outside frames are skipped.
export function frames(bytes) {
  const out = [];
  let i = 0;
  while (i + 8 <= bytes.length) {
    if (bytes[i] !== 0xa5 || bytes[i + 1] !== 0x5a) {
      i++;
      continue;
    }
    const len = bytes[i + 3];
    const end = i + 6 + len + 2;
    if (len > 48 || end > bytes.length) {
      i++;
      continue;
    }
    const body = bytes.subarray(i + 2, i + 6 + len);
    const crc = bytes[end - 2] | (bytes[end - 1] << 8);
    if (crc16(body) !== crc) {
      i++;
      continue;
    }
    out.push({ type: bytes[i + 2], seq: bytes[i + 4] | (bytes[i + 5] << 8), payload: bytes.subarray(i + 6, i + 6 + len) });
    i = end;
  }
  return out;
}

// The first config frame's fields (docs/protocol.md, "Config frame"), or null.
export function firstConfig(bytes) {
  const f = frames(bytes).find((x) => x.type === 0x02);
  if (!f) return null;
  const p = f.payload;
  return {
    protocol: p[0],
    accelCode: p[1],
    gyroCode: p[2],
    magBits: p[3],
    rateHz: p[4] | (p[5] << 8),
    firmware: `${p[10]}.${p[11]}.${p[12]}`,
    sensors: p[13],
    baud: (p[14] | (p[15] << 8) | (p[16] << 16)) + p[17] * 2 ** 24,
  };
}

// Counts of each frame type: { data, config, status, baro, statuses: [[code, arg, addr]] }.
export function frameCounts(bytes) {
  const c = { data: 0, config: 0, status: 0, baro: 0, statuses: [] };
  for (const f of frames(bytes)) {
    if (f.type === 0x01) c.data++;
    else if (f.type === 0x02) c.config++;
    else if (f.type === 0x03) {
      c.status++;
      c.statuses.push([f.payload[0], f.payload[1], f.payload[2]]);
    } else if (f.type === 0x04) c.baro++;
  }
  return c;
}

// The init script (runs in the page before the app): a `navigator.serial` with one port playing
// `b64` (the board's bytes) from open(), `bytesPerSec` paced every `chunkMs`; after the last byte the
// port stays open and silent. `window.__emuPort`: { opens, sent, total, baud }.
export function emulatedPortScript({ b64, bytesPerSec, chunkMs }) {
  const bin = atob(b64);
  const data = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) data[i] = bin.charCodeAt(i);
  const ctl = { opens: 0, sent: 0, total: data.length, baud: 0 };
  const serial = new EventTarget();
  const port = new EventTarget();
  port.readable = null;
  port.open = async (opts) => {
    if (!opts || typeof opts.baudRate !== 'number') throw new TypeError('baudRate is required');
    ctl.opens++;
    ctl.baud = opts.baudRate;
    ctl.sent = 0;
    const t0 = performance.now();
    port.readable = new ReadableStream({
      // Each pull enqueues one chunk (a pull that enqueued nothing would not be called again).
      async pull(controller) {
        for (;;) {
          await new Promise((r) => setTimeout(r, chunkMs));
          if (ctl.sent >= data.length) await new Promise(() => {}); // silent, still open
          // Bytes due by now at the link's rate (timer lateness does not slow the stream down).
          const due = Math.min(data.length, Math.floor(((performance.now() - t0) / 1000) * bytesPerSec));
          if (due > ctl.sent) {
            controller.enqueue(data.slice(ctl.sent, due));
            ctl.sent = due;
            return;
          }
        }
      },
    });
  };
  port.close = async () => {};
  port.getInfo = () => ({ usbVendorId: 0x1cbe, usbProductId: 0x00fd });
  serial.requestPort = async () => port;
  serial.getPorts = async () => (ctl.opens > 0 ? [port] : []);
  window.__emuPort = ctl;
  Object.defineProperty(navigator, 'serial', { value: serial, configurable: true });
}
