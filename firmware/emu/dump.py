#!/usr/bin/env python3
"""Lists the imu-wire frames of a stream the emulator wrote (a quick look without cargo; the
tests decode with imu-wire itself): `python3 firmware/emu/dump.py all.bin [--data]`."""
import struct
import sys

NAMES = {1: "data", 2: "config", 3: "status", 4: "baro"}


def crc16(b):
    """CRC-16/IBM-3740 (poly 0x1021, init 0xFFFF), as docs/protocol.md."""
    c = 0xFFFF
    for x in b:
        c ^= x << 8
        for _ in range(8):
            c = ((c << 1) ^ 0x1021) if c & 0x8000 else (c << 1)
            c &= 0xFFFF
    return c


def frames(data):
    i = 0
    while i + 8 <= len(data):
        if data[i] != 0xA5 or data[i + 1] != 0x5A:
            i += 1
            continue
        ty, n = data[i + 2], data[i + 3]
        end = i + 6 + n + 2
        if end > len(data):
            break
        seq = struct.unpack_from("<H", data, i + 4)[0]
        ok = crc16(data[i + 2:i + 6 + n]) == struct.unpack_from("<H", data, end - 2)[0]
        yield ty, seq, data[i + 6:i + 6 + n], ok
        i = end if ok else i + 1


def main():
    data = open(sys.argv[1], "rb").read()
    show_data = "--data" in sys.argv
    counts = {}
    for ty, seq, p, ok in frames(data):
        counts[ty] = counts.get(ty, 0) + 1
        if ty == 1 and not show_data:
            continue
        if ty == 1:
            dt, *w = struct.unpack_from("<H9h", p)
            temp, flags = struct.unpack_from("<hB", p, 20)
            print(f"{seq:5} data dt={dt} acc={w[0:3]} gyr={w[3:6]} mag={w[6:9]} temp={temp} flags=0x{flags:02X}")
        elif ty == 3:
            print(f"{seq:5} status code={p[0]} arg=0x{p[1]:02X} addr=0x{p[2]:02X} sensors=0x{p[3]:02X}")
        elif ty == 2:
            print(f"{seq:5} config {p.hex()}")
        elif ty == 4:
            pq8, tc = struct.unpack_from("<Ii", p)
            print(f"{seq:5} baro {pq8 / 256:.2f} Pa {tc / 100:.2f} C")
        if not ok:
            print("      (CRC mismatch)")
    print({NAMES.get(k, k): v for k, v in counts.items()})


if __name__ == "__main__":
    main()
