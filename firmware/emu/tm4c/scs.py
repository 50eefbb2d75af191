"""Cortex-M4 System Control Space: SysTick, DWT cycle counter, DCB DEMCR, SCB (TM4C123GH6PM
datasheet section 3.2 "Register Map", 3.3 "System Timer (SysTick) Register Descriptions",
3.5 "System Control Block (SCB)"; ARMv7-M Architecture Reference Manual C1.8 "DWT" for CYCCNT).

SysTick (3.3.1-3.3.3): STCTRL ENABLE, CLK_SRC (1 = system clock, 0 = PIOSC/4), COUNT (set when
the counter reaches 0, cleared by a read of STCTRL or any write of STCURRENT), STRELOAD,
STCURRENT (reads the 24-bit down counter; a write clears it). The counter is a function of the
cycle count, not stepped.
DWT: CTRL (CYCCNTENA; NUMCOMP 4 read back), CYCCNT counting CPU cycles while DEMCR.TRCENA and
CYCCNTENA are set; writes set it. DCB DEMCR is storage with TRCENA honoured.
SCB: CPUID reads the Cortex-M4 r0p1 value (0x410FC241, 3.5.4); CPACR (3.5.x, FPU access) is
storage (Unicorn runs the FPU regardless); VTOR, AIRCR, SCR, CCR, SHP, SHCSR are storage.
Not modelled: NVIC (no interrupt is ever taken), the MPU, ITM/TPIU, SysTick interrupts.
"""

STCTRL = 0xE010
STRELOAD = 0xE014
STCURRENT = 0xE018
DWT_CTRL = 0x1000
DWT_CYCCNT = 0x1004
DEMCR = 0xEDFC
CPUID = 0xED00


class Scs:
    def __init__(self, clock):
        self.clock = clock
        self.regs = {}
        self.st_ctrl = 0
        self.st_reload = 0
        self.st_anchor = None  # (cycles at anchor, counter value at anchor)
        self.st_zeros_seen = 0
        self.cyc_base = 0  # CYCCNT = cycles - cyc_base while counting
        self.cyc_frozen = 0
        self.cyc_running = False

    # ---- SysTick -----------------------------------------------------------------------
    def _st_period_cycles(self):
        """CPU cycles per SysTick count (1, or 4 PIOSC periods when CLK_SRC=0)."""
        if self.st_ctrl & 4:
            return 1
        return max(1, (4 * self.clock.sysclk_hz()) // 16_000_000)

    def _st_state(self):
        """(value, zeros since anchor)."""
        if not (self.st_ctrl & 1) or self.st_anchor is None:
            return (self.st_anchor[1] if self.st_anchor else 0), 0
        c0, v0 = self.st_anchor
        e = (self.clock.cycles - c0) // self._st_period_cycles()
        period = self.st_reload + 1
        if v0 > 0:
            if e < v0:
                return v0 - e, 0
            k = e - v0
            return (period - k % period) % period, 1 + k // period
        # from 0: the next count reloads
        return (period - e % period) % period, e // period

    def _st_next_zero_ticks(self):
        if not (self.st_ctrl & 1) or self.st_anchor is None or self.st_reload == 0:
            return None
        value, _ = self._st_state()
        n = value if value > 0 else self.st_reload + 1
        return self.clock.ticks + n * self._st_period_cycles() * self.clock.tpc

    def next_event(self):
        return self._st_next_zero_ticks()

    def _st_reanchor(self, value):
        self.st_anchor = (self.clock.cycles, value)
        self.st_zeros_seen = 0

    # ---- DWT ---------------------------------------------------------------------------
    def _cyccnt(self):
        if self.cyc_running:
            return (self.clock.cycles - self.cyc_base) & 0xFFFFFFFF
        return self.cyc_frozen

    def _cyc_update_running(self):
        running = bool(self.regs.get(DWT_CTRL, 0) & 1) and bool(self.regs.get(DEMCR, 0) & (1 << 24))
        if running and not self.cyc_running:
            self.cyc_base = self.clock.cycles - self.cyc_frozen
        elif not running and self.cyc_running:
            self.cyc_frozen = self._cyccnt()
        self.cyc_running = running

    def is_time_source(self, off):
        return off in (DWT_CYCCNT, STCURRENT)

    def read(self, off):
        if off == STCTRL:
            _, zeros = self._st_state()
            count = zeros > self.st_zeros_seen
            self.st_zeros_seen = zeros
            return self.st_ctrl | (1 << 16 if count else 0)
        if off == STRELOAD:
            return self.st_reload
        if off == STCURRENT:
            return self._st_state()[0]
        if off == DWT_CTRL:
            return 0x40000000 | (self.regs.get(DWT_CTRL, 0) & 0x1FFF)
        if off == DWT_CYCCNT:
            return self._cyccnt()
        if off == CPUID:
            return 0x410FC241
        return self.regs.get(off, 0)

    def write(self, off, value):
        if off == STCTRL:
            was = self.st_ctrl & 1
            value_now = self._st_state()[0] if self.st_anchor else 0
            self.st_ctrl = value & 7
            if (value & 1) and not was:
                self._st_reanchor(value_now)
            elif not (value & 1):
                self.st_anchor = (self.clock.cycles, value_now)
            return
        if off == STRELOAD:
            self.st_reload = value & 0xFFFFFF
            return
        if off == STCURRENT:
            self._st_reanchor(0)
            return
        if off == DWT_CYCCNT:
            self.cyc_base = self.clock.cycles - value
            self.cyc_frozen = value
            return
        self.regs[off] = value
        if off in (DWT_CTRL, DEMCR):
            self._cyc_update_running()
