"""MPU-9250 (InvenSense "MPU-9250 Register Map and Descriptions" rev 1.6, and the product
specification rev 1.1 for timing).

Modelled registers: SMPLRT_DIV 0x19 (4.4: sample rate = internal rate / (1 + SMPLRT_DIV)), CONFIG
0x1A (4.5: FIFO_MODE bit 6, DLPF_CFG), GYRO_CONFIG 0x1B (4.6: GYRO_FS_SEL, 131/65.5/32.8/16.4
LSB per deg/s), ACCEL_CONFIG 0x1C (4.7: ACCEL_FS_SEL, 16384/8192/4096/2048 LSB per g),
ACCEL_CONFIG2 0x1D, FIFO_EN 0x23 (4.10: TEMP 0x80, GYRO_X/Y/Z 0x40/0x20/0x10, ACCEL 0x08),
INT_PIN_CFG 0x37 (4.18: BYPASS_EN bit 1 connects the AK8963 to the host bus; INT_ANYRD_2CLEAR
bit 4), INT_ENABLE 0x38, INT_STATUS 0x3A (4.20: RAW_DATA_RDY_INT bit 0, FIFO_OFLOW_INT bit 4,
cleared by reading INT_STATUS, or by any read with INT_ANYRD_2CLEAR), ACCEL_XOUT_H..GYRO_ZOUT_L
0x3B-0x48 (4.23-4.25, big-endian; TEMP_degC = TEMP_OUT/333.87 + 21, 4.24), USER_CTRL 0x6A
(4.27: FIFO_EN bit 6, FIFO_RST bit 2 self-clearing), PWR_MGMT_1 0x6B (4.28: H_RESET bit 7 resets
every register, SLEEP bit 6; reset value 0x01), FIFO_COUNTH/L 0x72/0x73 (4.31, 13-bit byte count,
the pair latched when COUNTH is read), FIFO_R_W 0x74 (4.32: reads pop the 512-byte FIFO, the
register pointer does not advance; empty reads repeat the last byte), WHO_AM_I 0x75 (0x71).
FIFO (4.10, product spec 4.17): each sample appends the enabled registers in register order
(accel 6, temp 2, gyro x/y/z 2 each); when full, a new sample replaces the oldest bytes
(FIFO_MODE 0) or is dropped (FIFO_MODE 1), and FIFO_OFLOW_INT is set.
Timing: the internal sample rate is 1 kHz (the DLPF on, DLPF_CFG 1..6, as the firmware sets)
from the chip's own clock, `clock_error` fast (+0.4 %): samples come every (1 + SMPLRT_DIV) ms /
1.004 of true time, from the last H_RESET, SMPLRT_DIV or CONFIG write. The data registers hold
the latest sample; a read transaction sees them as they were at its address phase (the register
map's "burst read" coherence).
Not modelled: the 8/32 kHz rates (DLPF_CFG 0/7, FCHOICE), the DMP, the auxiliary I2C master
(I2C_MST_*, EXT_SENS_DATA), wake-on-motion, self-test, the INT pin, the FIFO's SLV0-2 data,
accelerometer/gyro filtering (the value is the motion at the sample instant).
"""
from .motion import accel_g, clip16, dither, gyro_dps, temp_c
from .regchip import RegChip

SMPLRT_DIV, CONFIG, GYRO_CONFIG, ACCEL_CONFIG, ACCEL_CONFIG2 = 0x19, 0x1A, 0x1B, 0x1C, 0x1D
FIFO_EN, INT_PIN_CFG, INT_ENABLE, INT_STATUS, ACCEL_XOUT_H = 0x23, 0x37, 0x38, 0x3A, 0x3B
USER_CTRL, PWR_MGMT_1, FIFO_COUNTH, FIFO_COUNTL, FIFO_R_W, WHO_AM_I = 0x6A, 0x6B, 0x72, 0x73, 0x74, 0x75
FIFO_SIZE = 512


class Mpu9250(RegChip):
    name = "MPU-9250"

    def __init__(self, clock, log, truth, address=0x68, who_am_i=0x71, clock_error=0.004,
                 sampling=True):
        super().__init__(clock, log)
        self.address = address
        self.who_am_i = who_am_i
        self.clock_error = clock_error
        self.sampling = sampling
        self.truth = truth  # list of samples [k, t_s, ax, ay, az, temp, gx, gy, gz]
        self.present = True
        self.k = 0  # global sample index (never reset, so truth stays unambiguous)
        self.power_on()

    def power_on(self):
        self.regs = bytearray(128)
        self.regs[PWR_MGMT_1] = 0x01
        self.regs[WHO_AM_I] = self.who_am_i
        self.fifo = bytearray()
        self.last_fifo = 0
        self.shadow = None
        self.count_latch = None
        self._anchor()

    def period_ticks(self):
        return (1 + self.regs[SMPLRT_DIV]) * self.clock.ticks_of(1e-3) / (1 + self.clock_error)

    def _anchor(self):
        self.anchor_ticks = self.clock.ticks
        self.anchor_n = 0

    def acks(self, addr):
        return self.present and addr == self.address

    def bypass(self):
        return self.present and bool(self.regs[INT_PIN_CFG] & 0x02)

    def update(self):
        if not self.sampling or self.regs[PWR_MGMT_1] & 0x40 or not self.present:
            self._anchor_keep()
            return
        p = self.period_ticks()
        now = self.clock.ticks
        while self.anchor_ticks + (self.anchor_n + 1) * p <= now:
            self.anchor_n += 1
            self._sample(self.anchor_ticks + self.anchor_n * p)

    def _anchor_keep(self):
        self.anchor_ticks = self.clock.ticks
        self.anchor_n = 0

    def _sample(self, t_ticks):
        self.k += 1
        k = self.k
        t = t_ticks / self.clock.ticks_of(1.0)
        afs = 16384 >> ((self.regs[ACCEL_CONFIG] >> 3) & 3)
        gfs = 131.0 / (1 << ((self.regs[GYRO_CONFIG] >> 3) & 3))
        acc = [clip16(a * afs + dither(k, i)) for i, a in enumerate(accel_g(t))]
        gyr = [clip16(g * gfs + dither(k, 3 + i)) for i, g in enumerate(gyro_dps(t))]
        temp = clip16((temp_c(t) - 21.0) * 333.87 + dither(k, 6))
        words = acc + [temp] + gyr
        for i, w in enumerate(words):
            self.regs[ACCEL_XOUT_H + 2 * i] = (w >> 8) & 0xFF
            self.regs[ACCEL_XOUT_H + 2 * i + 1] = w & 0xFF
        self.regs[INT_STATUS] |= 0x01
        self.truth.append([k, round(t, 9)] + words)
        if self.regs[USER_CTRL] & 0x40:
            en = self.regs[FIFO_EN]
            data = bytearray()
            raw = self.regs[ACCEL_XOUT_H:ACCEL_XOUT_H + 14]
            if en & 0x08:
                data += raw[0:6]
            if en & 0x80:
                data += raw[6:8]
            for bit, off in ((0x40, 8), (0x20, 10), (0x10, 12)):
                if en & bit:
                    data += raw[off:off + 2]
            if data:
                if len(self.fifo) + len(data) > FIFO_SIZE:
                    self.regs[INT_STATUS] |= 0x10
                    if self.regs[CONFIG] & 0x40:
                        return
                    del self.fifo[:len(self.fifo) + len(data) - FIFO_SIZE]
                self.fifo += data

    def begin_read(self):
        self.shadow = bytes(self.regs[ACCEL_XOUT_H:ACCEL_XOUT_H + 14])

    def end_read(self):
        self.shadow = None
        self.count_latch = None

    def next_ptr(self, p):
        return p if p == FIFO_R_W else (p + 1) & 0x7F

    def read_reg(self, r):
        r &= 0x7F
        if self.regs[INT_PIN_CFG] & 0x10 and r != INT_STATUS:
            self.regs[INT_STATUS] = 0
        if ACCEL_XOUT_H <= r < ACCEL_XOUT_H + 14 and self.shadow is not None:
            return self.shadow[r - ACCEL_XOUT_H]
        if r == INT_STATUS:
            v = self.regs[INT_STATUS]
            self.regs[INT_STATUS] = 0
            return v
        if r == FIFO_COUNTH:
            self.count_latch = len(self.fifo)
            return (self.count_latch >> 8) & 0x1F
        if r == FIFO_COUNTL:
            n = self.count_latch if self.count_latch is not None else len(self.fifo)
            self.count_latch = None
            return n & 0xFF
        if r == FIFO_R_W:
            if self.fifo:
                self.last_fifo = self.fifo.pop(0)
            return self.last_fifo
        return self.regs[r]

    def write_reg(self, r, v):
        r &= 0x7F
        if r in (WHO_AM_I, INT_STATUS, FIFO_COUNTH, FIFO_COUNTL) or ACCEL_XOUT_H <= r < ACCEL_XOUT_H + 14:
            return  # read-only
        if r == PWR_MGMT_1 and v & 0x80:
            self.log(f"MPU-9250 0x{self.address:02X}: H_RESET")
            self.power_on()
            return
        if r == FIFO_R_W:
            if len(self.fifo) < FIFO_SIZE:
                self.fifo.append(v)
            return
        if r == USER_CTRL and v & 0x04:
            self.fifo = bytearray()
            v &= ~0x04
        if r == USER_CTRL and v & 0x01:
            v &= ~0x01  # SIG_COND_RST self-clears
        self.regs[r] = v
        if r in (SMPLRT_DIV, CONFIG, PWR_MGMT_1):
            self._anchor()

    # -- scenario ---------------------------------------------------------------------------
    def leave(self):
        self.update()
        self.present = False
        self.log(f"MPU-9250 0x{self.address:02X} leaves the bus")

    def come_back(self):
        self.present = True
        self.power_on()
        self.log(f"MPU-9250 0x{self.address:02X} back on the bus (registers at their reset values)")
