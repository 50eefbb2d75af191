// A fake `navigator.serial` for the end-to-end test, installed before the app loads (context.addInitScript):
// one port whose stream carries real imu-wire frames (docs/protocol.md: a config frame once a second and
// 200 data frames a second of a board lying still), with test controls on `window.__fakeSerial`:
// choose() closes the "port picker" (requestPort() waits for it), unplug() fires `disconnect` and errors the
// stream as Chromium does, replug() fires `connect` on navigator.serial; `opens` counts port.open() calls.
export function fakeSerialScript() {
  // CRC-16/IBM-3740: poly 0x1021, init 0xFFFF, no reflection.
  const crc16 = (bytes) => {
    let c = 0xffff;
    for (const b of bytes) {
      c ^= b << 8;
      for (let i = 0; i < 8; i++) c = c & 0x8000 ? ((c << 1) ^ 0x1021) & 0xffff : (c << 1) & 0xffff;
    }
    return c;
  };
  let seq = 0;
  const frame = (type, payload) => {
    const body = [type, payload.length, seq & 0xff, (seq >> 8) & 0xff, ...payload];
    seq = (seq + 1) & 0xffff;
    const c = crc16(body);
    return [0xa5, 0x5a, ...body, c & 0xff, c >> 8];
  };
  const u16 = (v) => [v & 0xff, (v >> 8) & 0xff];
  const i16 = (v) => u16(v < 0 ? v + 0x10000 : v);
  const u32 = (v) => [v & 0xff, (v >> 8) & 0xff, (v >> 16) & 0xff, (v >>> 24) & 0xff];
  // Protocol 1, +-2 g, +-250 deg/s, 16-bit magnetometer, 200 Hz, DLPF 2, ASA 128, firmware 0.1.0, MPU + AK, 115200 baud.
  const config = () => frame(0x02, [1, 0, 0, 16, ...u16(200), 2, 128, 128, 128, 0, 1, 0, 0b011, ...u32(115200)]);
  let n = 0;
  const data = () => {
    n++;
    // Still, z up: 1 g = 16384 counts; a little noise; the magnetometer fresh every other frame.
    const jitter = () => Math.round((Math.random() - 0.5) * 40);
    return frame(0x01, [
      ...u16(5000),
      ...i16(jitter()), ...i16(jitter()), ...i16(16384 + jitter()),
      ...i16(jitter()), ...i16(jitter()), ...i16(jitter()),
      ...i16(140 + jitter()), ...i16(-60 + jitter()), ...i16(-280 + jitter()),
      ...i16(1336),
      n % 2 ? 1 : 0,
    ]);
  };

  const serial = new EventTarget();
  const port = new EventTarget();
  const ctl = { opens: 0, choose: null, unplug: null, replug: null };
  let unplugged = false;
  let fail = null;
  port.readable = null;
  port.open = async (opts) => {
    if (!opts || typeof opts.baudRate !== 'number') throw new TypeError('baudRate is required');
    if (unplugged) throw new DOMException('The device has been lost.', 'NetworkError');
    ctl.opens++;
    fail = null;
    let tick = 0;
    port.readable = new ReadableStream({
      pull(controller) {
        return new Promise((r) => setTimeout(r, 20)).then(() => {
          if (fail) {
            controller.error(fail);
            return;
          }
          const bytes = [];
          if (tick++ % 50 === 0) bytes.push(...config());
          for (let i = 0; i < 4; i++) bytes.push(...data());
          controller.enqueue(new Uint8Array(bytes));
        });
      },
    });
  };
  port.close = async () => {};
  let picked = null;
  serial.requestPort = () =>
    new Promise((resolve) => {
      picked = () => resolve(port);
    });
  serial.getPorts = async () => (ctl.opens > 0 && !unplugged ? [port] : []);
  ctl.choose = () => picked && picked();
  ctl.unplug = () => {
    unplugged = true;
    port.dispatchEvent(new Event('disconnect'));
    fail = new DOMException('The device has been lost.', 'NetworkError');
  };
  ctl.replug = () => {
    unplugged = false;
    serial.dispatchEvent(new Event('connect'));
  };
  window.__fakeSerial = ctl;
  Object.defineProperty(navigator, 'serial', { value: serial, configurable: true });
}
