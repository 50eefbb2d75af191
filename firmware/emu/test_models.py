"""Unit tests of the register and chip models against datasheet facts (run by
crates/board-emu/tests/models.rs, or `python3 -m unittest discover -s firmware/emu -p 'test_*.py'`)."""
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from chips.ak8963 import Ak8963  # noqa: E402
from chips.bmp280 import compensate_p, compensate_t, invert  # noqa: E402
from chips.mpu9250 import Mpu9250  # noqa: E402
from tm4c.clock import Clock  # noqa: E402
from tm4c.gpio import Gpio  # noqa: E402
from tm4c.i2c import ADRACK, BUSBSY, BUSY, ERROR, IDLE, I2cBus, I2cMaster  # noqa: E402
from tm4c.scs import Scs  # noqa: E402
from tm4c.uart import Uart  # noqa: E402


def log(_msg):
    pass


class Bmp280(unittest.TestCase):
    def test_datasheet_example(self):
        # BMP280 datasheet 3.12: adc_T 519888 -> 25.08 degC, adc_P 415148 -> 100653.27 Pa
        t, t_fine = compensate_t(519888)
        self.assertAlmostEqual(t, 25.08, places=2)
        self.assertAlmostEqual(compensate_p(415148, t_fine), 100653.27, delta=0.01)
        self.assertEqual(invert(100653.27, 25.0825), (519888, 415148))


class UartTiming(unittest.TestCase):
    def test_115200_8n1_byte_time_and_fifo(self):
        c = Clock()
        c.tpc = 5  # 80 MHz
        u = Uart(c)
        # 80 MHz / (16 * 115200) = 43.40 -> IBRD 43, FBRD round(0.4028 * 64) = 26 (14.3.2)
        u.write(0x024, 43)
        u.write(0x028, 26)
        u.write(0x02C, 0x70)  # 8 bits, FIFO on
        u.write(0x030, 0x301)
        self.assertAlmostEqual(u.baud(), 115200, delta=20)
        for b in range(17):
            u.write(0x000, b)
        self.assertTrue(u.read(0x018) & (1 << 5), "TXFF after 16 bytes in the FIFO + 1 in the shifter")
        c.jump_to(Clock.ticks_of(17 * 10 / u.baud()) - 100)
        self.assertEqual(len(u.finish()), 16, "the 17th byte still on the wire")
        c.jump_to(Clock.ticks_of(17 * 10 / u.baud()) + 10)
        self.assertEqual(len(u.finish()), 17)
        self.assertTrue(u.read(0x018) & (1 << 7), "TXFE once sent")


class I2cModes(unittest.TestCase):
    def master(self, mode):
        c = Clock()
        c.tpc = 5
        bus = I2cBus(c, log)
        m = I2cMaster(c, bus, mode, log)
        bus.master = m
        m.write(0x020, 0x10)  # MFE
        m.write(0x00C, 9)  # TPR 9: 400 kHz at 80 MHz (16.3.1.2)
        return c, m

    def nack(self, mode):
        c, m = self.master(mode)
        m.write(0x000, 0x76 << 1)
        m.write(0x004, 0x03)  # START RUN, nobody at 0x76
        self.assertEqual(m.read(0x004) & BUSY, BUSY)
        c.jump_to(m.next_event())
        return c, m

    def test_scl_period_and_byte_time(self):
        c, m = self.master("keep")
        self.assertEqual(m.scl_ticks(), 20 * 10 * 5)  # 2.5 us = 1 / 400 kHz
        self.assertEqual(Clock.ticks_of(2.5e-6), m.scl_ticks())

    def test_keep_holds_error_and_bus_until_stop(self):
        c, m = self.nack("keep")
        for _ in range(2):
            self.assertEqual(m.read(0x004) & (ERROR | ADRACK | BUSBSY), ERROR | ADRACK | BUSBSY)
        m.write(0x004, 0x04)  # STOP
        c.jump_to(m.next_event())
        self.assertEqual(m.read(0x004), IDLE)

    def test_release_frees_the_bus(self):
        c, m = self.nack("release")
        self.assertEqual(m.read(0x004), ERROR | ADRACK | IDLE)
        self.assertEqual(m.read(0x004), IDLE)

    def test_busy_clears_error_keeps_busbsy(self):
        c, m = self.nack("busy")
        self.assertEqual(m.read(0x004), ERROR | ADRACK | BUSBSY)
        self.assertEqual(m.read(0x004), BUSBSY)
        m.write(0x004, 0x04)
        c.jump_to(m.next_event())
        self.assertEqual(m.read(0x004), IDLE)

    def test_held_sda_released_by_gpio_clocks_only(self):
        c, m = self.master("keep")
        bus = m.bus
        pb = Gpio("B")
        bus.portb = pb
        pb.on_pin = bus.on_gpio
        pb.inputs = {2: bus.scl, 3: bus.sda}
        bus.hold_sda(5)
        self.assertEqual(m.read(0x02C), 0b01, "MBMON: SCL high, SDA low")
        self.assertTrue(m.read(0x004) & BUSBSY)
        pb.write(0x51C, 0x0C)  # DEN PB2, PB3
        pb.write(0x50C, 0x04)  # ODR PB2
        pb.write(0x400, 0x04)  # PB2 output
        for _ in range(4):
            pb.write(0x010, 0x00)  # GPIODATA mask 0x04 (address bit 4): SCL low
            pb.write(0x010, 0x04)  # release
        self.assertEqual(pb.read(0x020), 0x00, "PB3 reads SDA still low after 4 clocks")
        pb.write(0x010, 0x00)
        pb.write(0x010, 0x04)
        self.assertEqual(pb.read(0x020), 0x08, "released after the 5th")
        self.assertFalse(m.read(0x004) & BUSBSY)


class SysTick(unittest.TestCase):
    def test_countflag_once_per_wrap_cleared_by_read(self):
        c = Clock()
        c.tpc = 5
        s = Scs(c)
        s.write(0xE014, 79_999)  # 1 ms at 80 MHz
        s.write(0xE018, 0)
        s.write(0xE010, 0x5)  # enable, system clock
        c.advance_cycles(79_999)
        self.assertFalse(s.read(0xE010) & (1 << 16))
        c.advance_cycles(1)
        self.assertTrue(s.read(0xE010) & (1 << 16))
        self.assertFalse(s.read(0xE010) & (1 << 16), "cleared by the read")
        self.assertEqual(s.next_event() - c.ticks, 80_000 * 5)


class Mpu(unittest.TestCase):
    def test_rate_fifo_and_who_am_i(self):
        c = Clock()
        c.tpc = 5
        truth = []
        mpu = Mpu9250(c, log, truth)
        mpu.write_reg(0x19, 2)  # SMPLRT_DIV 2: 333 Hz nominal
        mpu.write_reg(0x6A, 0x40)
        mpu.write_reg(0x23, 0xF8)
        c.jump_to(Clock.ticks_of(0.1))
        mpu.update()
        # 1.004 x 333.3 Hz for 0.1 s
        self.assertEqual(len(truth), int(0.1 * 1000 / 3 * 1.004))
        self.assertAlmostEqual(truth[1][1] - truth[0][1], 3e-3 / 1.004, delta=1e-9)
        self.assertEqual(mpu.read_reg(0x72) << 8 | mpu.read_reg(0x73), 14 * len(truth))
        self.assertEqual(mpu.read_reg(0x75), 0x71)
        first = bytes(mpu.read_reg(0x74) for _ in range(14))
        words = [int.from_bytes(first[i:i + 2], "big", signed=True) for i in range(0, 14, 2)]
        self.assertEqual(words, truth[0][2:])

    def test_ak8963_needs_bypass_and_fuse_rom(self):
        c = Clock()
        c.tpc = 5
        mpu = Mpu9250(c, log, [])
        ak = Ak8963(c, log, [], mpu)
        self.assertFalse(ak.acks(0x0C))
        mpu.write_reg(0x37, 0x02)
        self.assertTrue(ak.acks(0x0C))
        self.assertEqual(ak.read_reg(0x10), 0, "ASA reads 0 outside fuse-ROM mode")
        ak.write_reg(0x0A, 0x0F)
        self.assertEqual(ak.read_reg(0x10), 176)


if __name__ == "__main__":
    unittest.main()
