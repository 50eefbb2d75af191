#!/usr/bin/env python3
"""Prints the emulator's speed (emulated seconds per wall second) per scenario and I2C mode.

    python3 firmware/emu/bench.py [--seconds 2]

Runs every scenario once per mode, one after the other, on the release ELF (the `fast` scenario
on the 921600-baud ELF, skipped if it is not built) and prints a table: emulated s, wall s,
emulated s per wall s, basic blocks per emulated s, clock jumps per emulated s, UART bytes.
"""
import argparse
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
ROOT = os.path.dirname(os.path.dirname(HERE))
ELF = os.path.join(ROOT, "firmware/target/thumbv7em-none-eabihf/release/imu-lab-firmware")
ELF_FAST = os.path.join(ROOT, "firmware/target/baud-921600/thumbv7em-none-eabihf/release/imu-lab-firmware")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=2.0)
    a = ap.parse_args()
    try:
        import unicorn  # noqa: F401
    except ImportError:
        print("python3 cannot import unicorn: run `bash scripts/setup.sh --firmware`", file=sys.stderr)
        return 2
    import scenarios
    from tm4c.machine import Machine
    print(f"firmware emulator speed ({a.seconds:g} emulated s per run; CPU time of this process)")
    print(f"{'scenario':<14} {'mode':<8} {'emul s':>7} {'wall s':>7} {'cpu s':>7} {'emul/wall':>9} "
          f"{'emul/cpu':>9} {'blocks/s':>10} {'jumps/s':>9} {'UART B':>8}")
    for name in scenarios.SCENARIOS:
        elf = ELF_FAST if name == "fast" else ELF
        if not os.path.exists(elf):
            print(f"{name:<14} (no ELF at {os.path.relpath(elf, ROOT)}: build it first)")
            continue
        for mode in ("keep", "release", "busy"):
            m = Machine(elf, mode)
            scenarios.build(m, name, {})
            c0 = time.process_time()
            stream = m.run(a.seconds)
            cpu = time.process_time() - c0
            emu = m.clock.seconds()
            print(f"{name:<14} {mode:<8} {emu:>7.3f} {m.wall_s:>7.2f} {cpu:>7.2f} "
                  f"{emu / m.wall_s:>9.2f} {emu / max(cpu, 1e-9):>9.2f} {m.blocks / emu:>10.0f} "
                  f"{m.jumps / emu:>9.0f} {len(stream):>8}" + ("  (hang)" if m.fault else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
