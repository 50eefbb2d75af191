#!/usr/bin/env python3
"""Runs the imu-lab release ELF on the emulated LaunchPad + CJMCU-10DOF (see README.md).

    python3 firmware/emu/run.py --elf firmware/target/thumbv7em-none-eabihf/release/imu-lab-firmware \
        --scenario all --mode keep --seconds 5 --out-stream all.bin --out-truth all.json

Writes the UART0 bytes as sent on the wire and the model's truth (JSON): every MPU-9250 sample
(global index, true time s, ACCEL_X/Y/Z, TEMP, GYRO_X/Y/Z counts), every AK8963 sample (index,
time, HX/HY/HZ counts, HOFL), the BMP280's adc values and the pressure/temperature they stand
for, the scenario's events, the LED changes and the emulator's own figures.
Exit code 0 when the run completed, 2 on a usage or setup problem, 3 when the CPU faulted.
"""
import argparse
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--elf", required=True, help="the firmware ELF (release build)")
    ap.add_argument("--scenario", default="all")
    ap.add_argument("--mode", default="keep", choices=("keep", "release", "busy"),
                    help="what an I2C address NACK leaves behind (see tm4c/i2c.py)")
    ap.add_argument("--seconds", type=float, default=5.0, help="emulated seconds")
    ap.add_argument("--out-stream", required=True)
    ap.add_argument("--out-truth", required=True)
    a = ap.parse_args(argv)
    try:
        import unicorn  # noqa: F401
    except ImportError:
        print("python3 cannot import unicorn: install it with `pip install unicorn==2.1.4` "
              "(or run `bash scripts/setup.sh --firmware`)", file=sys.stderr)
        return 2
    import scenarios
    from tm4c.elf import ElfError
    from tm4c.machine import Machine
    if a.scenario not in scenarios.SCENARIOS:
        print(f"unknown scenario {a.scenario!r}: choose one of {', '.join(scenarios.SCENARIOS)}",
              file=sys.stderr)
        return 2
    if not os.path.exists(a.elf):
        print(f"no firmware ELF at {a.elf}: build it with `cargo build --release` in firmware/",
              file=sys.stderr)
        return 2
    try:
        m = Machine(a.elf, a.mode)
    except ElfError as e:
        print(str(e), file=sys.stderr)
        return 2
    truth = {"scenario": a.scenario, "description": scenarios.SCENARIOS[a.scenario], "mode": a.mode,
             "seconds": a.seconds, "elf": os.path.abspath(a.elf)}
    scenarios.build(m, a.scenario, truth)
    stream = m.run(a.seconds)
    emulated = m.clock.seconds()
    truth["events"] = m.events
    truth["leds"] = m.led_log
    truth["uart"] = {"baud": round(m.uart0.baud(), 1), "bytes": len(stream),
                     "first_byte_s": round(m.uart0.out_times[0] / 400e6, 9) if m.uart0.out_times else None}
    truth["i2c"] = {"transfers": m.i2c0.transfers, "address_nacks": m.i2c0.nacks,
                    "gpio_scl_pulses": m.bus.gpio_scl_pulses}
    truth["fault"] = m.fault
    truth["emulator"] = {"emulated_s": round(emulated, 6), "wall_s": round(m.wall_s, 3),
                         "speed": round(emulated / m.wall_s, 3) if m.wall_s > 0 else None,
                         "cycles": m.clock.cycles, "blocks": m.blocks, "clock_jumps": m.jumps,
                         "jumped_s": round(m.jumped_ticks / 400e6, 6),
                         "sysclk_hz": m.clock.sysclk_hz(), "block_hook": m.block_hook,
                         "unmodelled_pages": sorted(m.unmodelled.values())}
    with open(a.out_stream, "wb") as f:
        f.write(stream)
    with open(a.out_truth, "w") as f:
        json.dump(truth, f, separators=(",", ":"))
    print(f"{a.scenario}/{a.mode}: {emulated:.3f} emulated s in {m.wall_s:.2f} wall s "
          f"({emulated / max(m.wall_s, 1e-9):.2f}x), {len(stream)} UART bytes, "
          f"{len(truth['mpu9250']['samples'])} MPU samples"
          + (f", FAULT: {m.fault}" if m.fault else ""), file=sys.stderr)
    return 3 if m.fault and m.fault.startswith("CPU") else 0


if __name__ == "__main__":
    sys.exit(main())
