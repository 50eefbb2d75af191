"""AK8963 magnetometer (AKM AK8963 datasheet MS1356-E-02, sections 6 and 8), reached through the
MPU-9250's bypass (register map 4.18: BYPASS_EN connects its auxiliary bus to the host's).

Modelled registers (8.2, 8.3): WIA 0x00 (0x48), INFO, ST1 0x02 (DRDY bit 0, DOR bit 1), HXL..HZH
0x03-0x08 (little-endian), ST2 0x09 (HOFL bit 3, BITM bit 4), CNTL1 0x0A (MODE[3:0], BIT bit 4:
0.6 uT/LSB at 14 bits, 0.15 uT/LSB at 16 bits, 8.3.6), CNTL2 0x0B (SRST), ASAX..ASAZ 0x10-0x12
(fuse ROM, readable only in fuse ROM access mode 0b1111, 6.3.6; else read 0).
Modes (6.3, 6.4): power-down 0000, single 0001 (one sample after 7.2 ms, then power-down),
continuous 1 0010 (8 Hz) and continuous 2 0110 (100 Hz) from the chip's own clock
(`clock_error`, -0.3 %), fuse ROM 1111. A mode change that does not come from power-down is
ignored and logged (6.3: "transit to power-down mode first"). Data protection (6.4.3.2): DRDY
turns 1 when a sample is ready; reading the data registers starts a data read, during which a new
sample is held back; reading ST2 ends it (DRDY and DOR clear, a held sample is then latched). DOR
is set when a sample replaces one that was never read. HOFL is set when |X|+|Y|+|Z| > 4912 uT
(6.4.3.3).
Not modelled: self-test, external trigger, the 100 us wait after power-down, the fuse ROM
contents beyond the three ASA bytes, I2CDIS.
"""
from .motion import clip16, dither, field_ut
from .regchip import RegChip

ADDRESS = 0x0C
WIA, INFO, ST1, HXL, ST2, CNTL1, CNTL2, ASAX = 0x00, 0x01, 0x02, 0x03, 0x09, 0x0A, 0x0B, 0x10
ASA = (176, 178, 165)  # fuse ROM sensitivity adjustment (a typical part)


class Ak8963(RegChip):
    name = "AK8963"

    def __init__(self, clock, log, truth, mpu, clock_error=-0.003):
        super().__init__(clock, log)
        self.mpu = mpu
        self.truth = truth
        self.clock_error = clock_error
        self.present = True
        self.j = 0
        self.power_on()

    def power_on(self):
        self.cntl1 = 0
        self.st1 = 0
        self.data = bytes(7)  # HXL..HZH, ST2 as latched
        self.pending = None
        self.in_read = False
        self.mode_at = 0
        self.n = 0

    def acks(self, addr):
        return self.present and addr == ADDRESS and self.mpu.bypass()

    def mode(self):
        return self.cntl1 & 0x0F

    def period_ticks(self):
        m = self.mode()
        hz = {0x2: 8.0, 0x6: 100.0}.get(m)
        if hz is None:
            return None
        return self.clock.ticks_of(1.0 / hz) / (1 + self.clock_error)

    def update(self):
        m = self.mode()
        now = self.clock.ticks
        if m == 0x1:
            t = self.mode_at + self.clock.ticks_of(7.2e-3)
            if now >= t:
                self._sample(t)
                self.cntl1 &= 0xF0
            return
        p = self.period_ticks()
        if p is None:
            return
        while self.mode_at + (self.n + 1) * p <= now:
            self.n += 1
            self._sample(self.mode_at + self.n * p)

    def _sample(self, t_ticks):
        self.j += 1
        t = t_ticks / self.clock.ticks_of(1.0)
        lsb = 0.15 if self.cntl1 & 0x10 else 0.6
        field = field_ut(t)
        counts = [clip16(f / lsb + dither(self.j, 7 + i)) for i, f in enumerate(field)]
        hofl = sum(abs(f) for f in field) > 4912
        st2 = (0x10 if self.cntl1 & 0x10 else 0) | (0x08 if hofl else 0)
        raw = b"".join((c & 0xFFFF).to_bytes(2, "little") for c in counts) + bytes([st2])
        self.truth.append([self.j, round(t, 9)] + counts + [int(hofl)])
        if self.in_read:
            self.pending = raw
            return
        if self.st1 & 1:
            self.st1 |= 0x02  # the previous sample was never read
        self.data = raw
        self.st1 |= 0x01

    def read_reg(self, r):
        if r == WIA:
            return 0x48
        if r == INFO:
            return 0x9A
        if r == ST1:
            return self.st1
        if HXL <= r < ST2:
            self.in_read = True
            return self.data[r - HXL]
        if r == ST2:
            v = self.data[6]
            self.in_read = False
            self.st1 = 0
            if self.pending is not None:
                self.data, self.pending = self.pending, None
                self.st1 = 0x01
            return v
        if r == CNTL1:
            return self.cntl1
        if ASAX <= r < ASAX + 3:
            return ASA[r - ASAX] if self.mode() == 0xF else 0
        return 0

    def write_reg(self, r, v):
        if r == CNTL1:
            new = v & 0x0F
            if self.mode() != 0 and new != 0:
                self.log(f"AK8963: mode 0x{new:X} set from mode 0x{self.mode():X} without power-down: ignored")
                return
            self.cntl1 = v & 0x1F
            self.mode_at = self.clock.ticks
            self.n = 0
        elif r == CNTL2 and v & 1:
            self.power_on()
