//! dt between updates from a free-running hardware cycle counter (thesis 6.5, word 1: the
//! period varies, so the board measures it instead of assuming the nominal rate).

/// Turns successive 32-bit cycle-counter readings into microsecond intervals; wrap-safe.
#[derive(Debug, Clone, Copy)]
pub struct DtClock {
    cycles_per_us: u32,
    last: Option<u32>,
    remainder: u32,
}

impl DtClock {
    /// A clock for a counter running at `hz` (80 MHz on the TM4C123 with the PLL).
    pub fn new(hz: u32) -> Self {
        Self {
            cycles_per_us: (hz / 1_000_000).max(1),
            last: None,
            remainder: 0,
        }
    }

    /// Microseconds since the previous call (0 on the first call). Sub-microsecond remainders
    /// carry over, so the sum of the intervals tracks the counter without drift. Intervals
    /// longer than one counter period (53 s at 80 MHz) cannot be told apart.
    pub fn tick(&mut self, now: u32) -> u32 {
        let Some(last) = self.last.replace(now) else {
            return 0;
        };
        let cycles = now.wrapping_sub(last) as u64 + self.remainder as u64;
        self.remainder = (cycles % self.cycles_per_us as u64) as u32;
        (cycles / self.cycles_per_us as u64) as u32
    }
}

/// Extends a 32-bit cycle counter (53.7 s at 80 MHz) to 64 bits; read it at least once per wrap.
#[derive(Debug, Clone, Copy)]
pub struct Cycles64 {
    last: u32,
    high: u64,
}

impl Cycles64 {
    /// Starts from the counter value `now`.
    pub fn new(now: u32) -> Self {
        Self { last: now, high: 0 }
    }

    /// The 64-bit count for the counter value `now`.
    pub fn extend(&mut self, now: u32) -> u64 {
        if now < self.last {
            self.high += 1 << 32;
        }
        self.last = now;
        self.high | now as u64
    }
}

/// A dt in microseconds for the 16-bit wire field: (value, saturated).
pub fn dt_to_wire(dt_us: u32) -> (u16, bool) {
    if dt_us > u16::MAX as u32 {
        (u16::MAX, true)
    } else {
        (dt_us as u16, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_across_wrap_without_drift() {
        let mut c = DtClock::new(80_000_000);
        let mut now = u32::MAX - 200_000;
        assert_eq!(c.tick(now), 0);
        let mut total = 0u64;
        for i in 0..1000u32 {
            let step = 240_000 + (i % 7) * 13; // 3 ms and a bit, not a whole number of us
            now = now.wrapping_add(step);
            total += c.tick(now) as u64;
        }
        let cycles: u64 = (0..1000u64).map(|i| 240_000 + (i % 7) * 13).sum();
        assert!(cycles / 80 - total <= 1, "{total} vs {}", cycles / 80);
        assert_eq!(dt_to_wire(70_000), (65535, true));
        assert_eq!(dt_to_wire(4_347), (4_347, false));
    }

    #[test]
    fn extends_across_two_wraps() {
        let mut c = Cycles64::new(u32::MAX - 10);
        assert_eq!(c.extend(u32::MAX - 5), u32::MAX as u64 - 5);
        assert_eq!(c.extend(4), (1u64 << 32) + 4);
        assert_eq!(c.extend(3_000_000_000), (1u64 << 32) + 3_000_000_000);
        assert_eq!(c.extend(7), (2u64 << 32) + 7);
    }
}
