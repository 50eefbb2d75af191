"""System Control (TM4C123GH6PM datasheet, section 5.5 "System Control Register Descriptions").

Modelled: RCC (5.5.10) and RCC2 (5.5.12) decide the system clock (5.2.5: PLL at 400 MHz, divided
by SYSDIV+1 or, with DIV400, by (SYSDIV2:SYSDIV2LSB)+1; BYPASS selects the oscillator), the PLL
lock (RIS.PLLLRIS 5.5.8, PLLSTAT.LOCK 5.5.21) reached a fixed 100 us after the PLL is powered up,
MOSCPUPRIS, the RCGC* clock gates (5.5.83-5.5.100 region 0x600), the SR* software resets (0x500,
5.5.65..) and the PR* peripheral-ready registers (0xA00), which read as RCGC & ~SR: a peripheral
is ready once clocked and out of reset. A write that releases a bit of SRI2C resets I2C0's
registers (5.5.73). DID0/DID1 read as a TM4C123GH6PM (5.5.1, 5.5.2).
Not modelled: the legacy RCGC0-2/SRCR0-2 registers beyond plain storage, deep sleep, the
hibernation clock, the PIOSC calibration, the brown-out controls.
"""
from .clock import Clock

RCC = 0x060
RCC2 = 0x070
RIS = 0x050
MISC = 0x058
PLLSTAT = 0x168
DID0 = 0x000
DID1 = 0x004
SR_BASE = 0x500
RCGC_BASE = 0x600
PR_BASE = 0xA00
SRI2C = 0x520

PLL_LOCK_S = 100e-6
RCC_RESET = 0x078E3AD1
RCC2_RESET = 0x07C06810
XTAL_HZ = {0x15: 16_000_000}


class Sysctl:
    def __init__(self, clock, machine):
        self.clock = clock
        self.m = machine
        self.regs = {RCC: RCC_RESET, RCC2: RCC2_RESET, DID0: 0x18050102, DID1: 0x10A1606E}
        self.pll_on_at = None
        self.plllris = False

    def _pll_powered(self):
        rcc, rcc2 = self.regs[RCC], self.regs[RCC2]
        if rcc2 & (1 << 31):
            return not rcc2 & (1 << 13)
        return not rcc & (1 << 13)

    def _pll_locked(self):
        return self.pll_on_at is not None and self.clock.ticks >= self.pll_on_at

    def next_event(self):
        if self.pll_on_at is not None and self.clock.ticks < self.pll_on_at:
            return self.pll_on_at
        return None

    def _update_clock(self):
        """System clock from RCC/RCC2 (datasheet 5.2.5, Table 5-5 and 5-6)."""
        rcc, rcc2 = self.regs[RCC], self.regs[RCC2]
        if rcc2 & (1 << 31):
            bypass = bool(rcc2 & (1 << 11))
            if rcc2 & (1 << 30):
                div = ((((rcc2 >> 23) & 0x3F) << 1) | ((rcc2 >> 22) & 1)) + 1
                pll_hz = 400_000_000
            else:
                div = ((rcc2 >> 23) & 0x3F) + 1
                pll_hz = 200_000_000
        else:
            bypass = bool(rcc & (1 << 11))
            div = ((rcc >> 23) & 0xF) + 1
            pll_hz = 200_000_000
        use_div = bool(rcc & (1 << 22)) or bool(rcc2 & (1 << 31) and rcc2 & (1 << 30))
        if not bypass and self._pll_locked():
            hz = pll_hz // div if use_div else pll_hz
        else:
            hz = 16_000_000 // (div if use_div else 1)
        hz = max(hz, 1_000_000)
        self.clock.tpc = max(1, Clock.ticks_of(1.0) // hz)

    def read(self, off):
        if off in (RIS, PLLSTAT):
            self._update_clock()
        if off == RIS:
            locked = self._pll_locked()
            return (1 << 8) | ((1 << 6) if (self.plllris or locked) else 0)
        if off == PLLSTAT:
            return 1 if self._pll_locked() else 0
        if PR_BASE <= off < PR_BASE + 0x100:
            return self.regs.get(RCGC_BASE + (off - PR_BASE), 0) & ~self.regs.get(SR_BASE + (off - PR_BASE), 0)
        return self.regs.get(off, 0)

    def write(self, off, value):
        old = self.regs.get(off, 0)
        if off == MISC:
            if value & (1 << 6):
                self.plllris = False
            return
        self.regs[off] = value
        if off in (RCC, RCC2):
            powered = self._pll_powered()
            if powered and self.pll_on_at is None:
                self.pll_on_at = self.clock.ticks + Clock.ticks_of(PLL_LOCK_S)
            elif not powered:
                self.pll_on_at = None
            self._update_clock()
        if off == SRI2C and (old & 1) and not (value & 1):
            self.m.i2c0.reset()
            self.m.log_event("SRI2C: I2C0 reset released")
        if off == SRI2C and (value & 1) and not (old & 1):
            self.m.i2c0.reset()

    def poll_clock(self):
        """Re-evaluates the system clock when the PLL locks while the firmware waits for it."""
        self._update_clock()
