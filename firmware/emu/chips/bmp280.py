"""BMP280 barometer (Bosch BST-BMP280-DS001, sections 3, 4 and 8).

Modelled (4.2 memory map, 4.3 register description): calib00..25 0x88-0xA1 holding the trimming
values of the datasheet's example (3.12 Table "Compensation formula example": dig_T1 27504,
dig_T2 26435, dig_T3 -1000, dig_P1 36477, dig_P2 -10685, dig_P3 3024, dig_P4 2855, dig_P5 140,
dig_P6 -7, dig_P7 15500, dig_P8 -14600, dig_P9 6000), id 0xD0 (0x58; a BME280 reports 0x60),
reset 0xE0 (0xB6 resets), status 0xF3 (measuring bit 3), ctrl_meas 0xF4 (osrs_t, osrs_p, mode),
config 0xF5 (t_sb, filter), press 0xF7-0xF9 and temp 0xFA-0xFC (20-bit adc, reset value
0x80000 until the first conversion ends, 4.3.6/4.3.7). Normal mode (3.6.3): a conversion every
t_measure + t_standby, t_measure typical = 1 + 2 N_T + 2 N_P + 0.5 ms (3.8.1, N the
oversampling counts), t_standby from config.t_sb (3.6.3 Table 11); forced mode: one conversion.
A burst read sees the registers as they were at its address phase (3.9 data readout, shadowing).
The raw adc values come from a known pressure and temperature (the datasheet's example,
100653.27 Pa at 25.08 degC, adc_T 519888 and adc_P 415148, by default) inverted through the floating-point compensation of 8.1,
so the compensated result is known; the truth records the pressure and temperature the floating-
point formula gives for the adc values written.
Not modelled: the IIR filter (the pressure is constant, so its output equals its input), the SPI
interface, the humidity of a BME280 (only its id).
"""
from .regchip import RegChip

CALIB = (27504, 26435, -1000, 36477, -10685, 3024, 2855, 140, -7, 15500, -14600, 6000)
T_SB_MS = (0.5, 62.5, 125.0, 250.0, 500.0, 1000.0, 2000.0, 4000.0)
OVERSAMPLING = (0, 1, 2, 4, 8, 16, 16, 16)


def compensate_t(adc_t):
    """Datasheet 8.1: temperature in degC and t_fine from adc_T (double precision)."""
    t1, t2, t3 = CALIB[0:3]
    var1 = (adc_t / 16384.0 - t1 / 1024.0) * t2
    var2 = ((adc_t / 131072.0 - t1 / 8192.0) * (adc_t / 131072.0 - t1 / 8192.0)) * t3
    t_fine = var1 + var2
    return t_fine / 5120.0, t_fine


def compensate_p(adc_p, t_fine):
    """Datasheet 8.1: pressure in Pa from adc_P and t_fine (double precision)."""
    p1, p2, p3, p4, p5, p6, p7, p8, p9 = CALIB[3:12]
    var1 = t_fine / 2.0 - 64000.0
    var2 = var1 * var1 * p6 / 32768.0
    var2 = var2 + var1 * p5 * 2.0
    var2 = var2 / 4.0 + p4 * 65536.0
    var1 = (p3 * var1 * var1 / 524288.0 + p2 * var1) / 524288.0
    var1 = (1.0 + var1 / 32768.0) * p1
    if var1 == 0:
        return 0.0
    p = 1048576.0 - adc_p
    p = (p - var2 / 4096.0) * 6250.0 / var1
    var1 = p9 * p * p / 2147483648.0
    var2 = p * p8 / 32768.0
    return p + (var1 + var2 + p7) / 16.0


def invert(target_pa, target_c):
    """adc_T, adc_P whose compensation is nearest to the target (bisection; both formulas are
    monotonic: temperature rises with adc_T, pressure falls with adc_P)."""
    lo, hi = 0, (1 << 20) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if compensate_t(mid)[0] < target_c:
            lo = mid + 1
        else:
            hi = mid
    adc_t = min((lo - 1, lo), key=lambda a: abs(compensate_t(a)[0] - target_c))
    t_fine = compensate_t(adc_t)[1]
    lo, hi = 0, (1 << 20) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if compensate_p(mid, t_fine) > target_pa:
            lo = mid + 1
        else:
            hi = mid
    adc_p = min((lo - 1, lo), key=lambda a: abs(compensate_p(a, t_fine) - target_pa))
    return adc_t, adc_p


class Bmp280(RegChip):
    name = "BMP280"

    def __init__(self, clock, log, truth, address=0x76, chip_id=0x58, pressure_pa=100653.27,
                 temperature_c=25.0825):
        super().__init__(clock, log)
        self.address = address
        self.chip_id = chip_id
        self.present = True
        self.adc_t, self.adc_p = invert(pressure_pa, temperature_c)
        t_c, t_fine = compensate_t(self.adc_t)
        truth.update({
            "address": address, "id": chip_id, "adc_t": self.adc_t, "adc_p": self.adc_p,
            "temperature_c": t_c, "pressure_pa": compensate_p(self.adc_p, t_fine),
            "conversions": []})
        self.truth = truth
        self.power_on()

    def power_on(self):
        self.regs = bytearray(256)
        for i, v in enumerate(CALIB):
            self.regs[0x88 + 2 * i:0x8A + 2 * i] = (v & 0xFFFF).to_bytes(2, "little")
        self.regs[0xD0] = self.chip_id
        self.regs[0xF7:0xFD] = bytes([0x80, 0, 0, 0x80, 0, 0])
        self.mode_at = 0
        self.n = 0
        self.shadow = None

    def acks(self, addr):
        return self.present and addr == self.address

    def t_measure_ticks(self):
        c = self.regs[0xF4]
        nt, np_ = OVERSAMPLING[(c >> 5) & 7], OVERSAMPLING[(c >> 2) & 7]
        ms = 1 + 2 * nt + (2 * np_ + 0.5 if np_ else 0)
        return self.clock.ticks_of(ms * 1e-3)

    def update(self):
        mode = self.regs[0xF4] & 3
        now = self.clock.ticks
        tm = self.t_measure_ticks()
        if mode == 3:
            cycle = tm + self.clock.ticks_of(T_SB_MS[(self.regs[0xF5] >> 5) & 7] * 1e-3)
            while self.mode_at + tm + self.n * cycle <= now:
                self._convert(self.mode_at + tm + self.n * cycle)
                self.n += 1
        elif mode in (1, 2) and self.n == 0 and self.mode_at + tm <= now:
            self._convert(self.mode_at + tm)
            self.n = 1
            self.regs[0xF4] &= ~3

    def _convert(self, t_ticks):
        p, t = self.adc_p, self.adc_t
        nt, np_ = OVERSAMPLING[(self.regs[0xF4] >> 5) & 7], OVERSAMPLING[(self.regs[0xF4] >> 2) & 7]
        if np_:
            self.regs[0xF7:0xFA] = bytes([(p >> 12) & 0xFF, (p >> 4) & 0xFF, (p & 0xF) << 4])
        if nt:
            self.regs[0xFA:0xFD] = bytes([(t >> 12) & 0xFF, (t >> 4) & 0xFF, (t & 0xF) << 4])
        if len(self.truth["conversions"]) < 20000:
            self.truth["conversions"].append(round(t_ticks / self.clock.ticks_of(1.0), 9))

    def begin_read(self):
        self.shadow = bytes(self.regs[0xF7:0xFD])

    def end_read(self):
        self.shadow = None

    def read_reg(self, r):
        if 0xF7 <= r <= 0xFC and self.shadow is not None:
            return self.shadow[r - 0xF7]
        if r == 0xF3:
            return 0
        return self.regs[r]

    def write_reg(self, r, v):
        if r == 0xE0:
            if v == 0xB6:
                self.power_on()
            return
        if r in (0xF4, 0xF5):
            self.regs[r] = v
            if r == 0xF4:
                self.mode_at = self.clock.ticks
                self.n = 0
