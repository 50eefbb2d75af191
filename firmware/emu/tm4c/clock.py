"""The emulated time base.

Time is kept in integer ticks of 2.5 ns (400 MHz, the TM4C123's PLL VCO output, datasheet 5.2.5),
so every system clock the RCC/RCC2 dividers can produce (400 MHz / (SYSDIV + 1)) is a whole
number of ticks per CPU cycle. The CPU clock advances by instruction counts (one cycle per
instruction, counted per basic block) and by jumps to the next scheduled event while the firmware
polls a flag that cannot change before it.
"""

TICK_HZ = 400_000_000


class Clock:
    def __init__(self):
        self.ticks = 0
        self.cycles = 0
        # 16 MHz PIOSC after reset (datasheet 5.2.5.1): 25 ticks per cycle.
        self.tpc = TICK_HZ // 16_000_000

    def sysclk_hz(self):
        return TICK_HZ // self.tpc

    def advance_cycles(self, n):
        self.cycles += n
        self.ticks += n * self.tpc

    def jump_to(self, ticks):
        """Jumps forward to `ticks` (whole cycles, rounded up)."""
        if ticks > self.ticks:
            n = -(-(ticks - self.ticks) // self.tpc)
            self.advance_cycles(n)

    def seconds(self, ticks=None):
        return (self.ticks if ticks is None else ticks) / TICK_HZ

    @staticmethod
    def ticks_of(seconds):
        return int(round(seconds * TICK_HZ))


class SharedClock(Clock):
    """The same clock kept in the C block hook's struct (native/blockclock.c), so the hook and
    the Python models advance one counter."""

    def __init__(self, struct):
        self._s = struct
        struct.tpc = TICK_HZ // 16_000_000

    @property
    def ticks(self):
        return self._s.ticks

    @ticks.setter
    def ticks(self, v):
        self._s.ticks = v

    @property
    def cycles(self):
        return self._s.cycles

    @cycles.setter
    def cycles(self, v):
        self._s.cycles = v

    @property
    def tpc(self):
        return self._s.tpc

    @tpc.setter
    def tpc(self, v):
        self._s.tpc = v

    def advance_cycles(self, n):
        s = self._s
        s.cycles += n
        s.ticks += n * s.tpc
