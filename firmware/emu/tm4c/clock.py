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
