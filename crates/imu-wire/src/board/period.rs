//! The MPU-9250's sample period measured against the MCU's cycle counter (thesis 6.5, word 1: the
//! board measures dt rather than assuming the nominal rate).
//!
//! The firmware reads the MPU-9250 FIFO in bursts, so it never sees a sample's instant. What it
//! does know exactly is how many samples the sensor has produced since the FIFO was enabled at
//! cycle `t0`: at a poll at cycle `t` with `N` samples counted, the first sample came within one
//! period after `t0` and the next one has not come yet, so `(N - 1) T < t - t0 < (N + 1) T`. The
//! long-run ratio `(t - t0) / N` is therefore the period with a relative error under `1 / N`
//! (0.8 % at 128 samples, 0.03 % after ten seconds at 333 Hz), whatever the sensor's clock error
//! (the MPU-9250's internal oscillator is specified to about +-1 %). Each sample's dt is this
//! period; the sub-microsecond remainder carries to the next frame, so the sum of the dt values
//! follows the sensor's clock without drift.

/// Samples counted before the measured period replaces the nominal one: the measurement's
/// worst-case error is then 1/128 = 0.8 %, less than the oscillator's +-1 % tolerance.
pub const MIN_SAMPLES: u64 = 128;

/// Fixed-point shift of the period, bits (Q.16 cycles).
const FRAC_BITS: u32 = 16;

/// The sensor's sample period from (cycles elapsed, samples received) since the stream started.
#[derive(Debug, Clone, Copy)]
pub struct SamplePeriod {
    /// MCU cycles per microsecond, Q.16.
    cycles_per_us_q16: u64,
    /// Nominal period, cycles Q.16.
    nominal_q16: u64,
    /// Cycles and samples of earlier segments (before a FIFO reset), at their last observation.
    done_cycles: u64,
    done_samples: u64,
    /// Cycle count at the start of the current segment (FIFO enabled).
    seg_start: u64,
    /// Cycles from `seg_start` and samples counted, at the last observation of this segment.
    seg_cycles: u64,
    seg_samples: u64,
    /// Sub-microsecond remainder carried to the next dt, cycles Q.16.
    carry_q16: u64,
}

impl SamplePeriod {
    /// An estimator for a counter at `cpu_hz` (a whole number of kHz; 80 MHz on the TM4C123) and
    /// a sensor whose nominal period is `nominal_us` microseconds; the first segment starts at
    /// cycle `now`.
    pub fn new(cpu_hz: u32, nominal_us: u32, now: u64) -> Self {
        let cycles_per_us_q16 = ((cpu_hz as u64) << FRAC_BITS) / 1_000_000;
        Self {
            cycles_per_us_q16: cycles_per_us_q16.max(1),
            nominal_q16: nominal_us as u64 * cycles_per_us_q16,
            done_cycles: 0,
            done_samples: 0,
            seg_start: now,
            seg_cycles: 0,
            seg_samples: 0,
            carry_q16: 0,
        }
    }

    /// Starts a new segment at cycle `now` (the FIFO was reset and re-enabled after an overflow):
    /// the samples lost in between are not counted, the last observation of the old segment is
    /// kept, and the dt remainder restarts.
    pub fn restart(&mut self, now: u64) {
        self.done_cycles += self.seg_cycles;
        self.done_samples += self.seg_samples;
        self.seg_start = now;
        self.seg_cycles = 0;
        self.seg_samples = 0;
        self.carry_q16 = 0;
    }

    /// Records that `samples` samples had arrived in this segment by cycle `now`.
    pub fn observe(&mut self, now: u64, samples: u64) {
        self.seg_cycles = now.saturating_sub(self.seg_start);
        self.seg_samples = samples;
    }

    /// True once enough samples were counted for the measured period to replace the nominal one.
    pub fn measured(&self) -> bool {
        self.done_samples + self.seg_samples >= MIN_SAMPLES
    }

    /// The period, cycles Q.16: measured once [`Self::measured`], else nominal.
    pub fn period_q16(&self) -> u64 {
        let n = self.done_samples + self.seg_samples;
        if n < MIN_SAMPLES {
            return self.nominal_q16;
        }
        ((self.done_cycles + self.seg_cycles) << FRAC_BITS) / n
    }

    /// The period, nanoseconds (for reports and tests).
    pub fn period_ns(&self) -> u64 {
        self.period_q16() * 1000 / self.cycles_per_us_q16
    }

    /// The nominal period, microseconds.
    pub fn nominal_us(&self) -> u32 {
        (self.nominal_q16 / self.cycles_per_us_q16) as u32
    }

    /// The next sample's dt, microseconds: the period with the remainder carried.
    pub fn next_dt_us(&mut self) -> u32 {
        self.carry_q16 += self.period_q16();
        let us = self.carry_q16 / self.cycles_per_us_q16;
        self.carry_q16 -= us * self.cycles_per_us_q16;
        us as u32
    }

    /// Samples the sensor should have produced in this segment by cycle `now` at the current
    /// period (for counting the samples an overflow lost).
    pub fn expected_samples(&self, now: u64) -> u64 {
        let period = self.period_q16().max(1);
        ((now.saturating_sub(self.seg_start) << FRAC_BITS) + period / 2) / period
    }

    /// Cycle count at the start of the current segment.
    pub fn segment_start(&self) -> u64 {
        self.seg_start
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec::Vec;

    const HZ: u32 = 80_000_000;

    /// Polls every 2 ms a sensor whose true period is `true_cycles` (first sample `phase` cycles
    /// after the start) and returns (dt of every sample, the estimator).
    fn run(
        nominal_us: u32,
        true_cycles: u64,
        phase: u64,
        seconds: u64,
    ) -> (Vec<u32>, SamplePeriod) {
        let t0 = 1_000_000u64;
        let mut p = SamplePeriod::new(HZ, nominal_us, t0);
        let mut dts = Vec::new();
        let mut handed_out = 0u64;
        let mut t = t0;
        while t < t0 + seconds * HZ as u64 {
            t += 160_000; // 2 ms
            let arrived = if t - t0 >= phase {
                (t - t0 - phase) / true_cycles + 1
            } else {
                0
            };
            p.observe(t, arrived);
            while handed_out < arrived {
                dts.push(p.next_dt_us());
                handed_out += 1;
            }
        }
        (dts, p)
    }

    #[test]
    fn measures_a_sensor_clock_off_by_0_7_percent() {
        // SMPLRT_DIV 2 at 1 kHz: nominal 3000 us; this sensor runs 0.7 % slow: 3021 us.
        let true_cycles = 241_680;
        for phase in [1u64, 120_000, 241_679] {
            let (dts, p) = run(3000, true_cycles, phase, 10);
            assert!(
                (3310..=3311).contains(&dts.len()),
                "10 s of 3021 us samples"
            );
            assert!(dts[..(MIN_SAMPLES as usize - 1)].iter().all(|&d| d == 3000));
            for (i, &d) in dts.iter().enumerate().skip(MIN_SAMPLES as usize) {
                // within 1 % of the true 3021 us period (plus the 1 us quantisation)
                assert!((d as f64 - 3021.0).abs() <= 3021.0 * 0.01 + 1.0, "{i}: {d}");
            }
            // after 10 s the period is known to 1/3310 of a period: 3021 +- 1 us.
            assert!(
                (p.period_ns() as i64 - 3_021_000).abs() < 1_000,
                "{}",
                p.period_ns()
            );
            // the last 2000 frames (past the first few seconds) sit within 0.1 %
            assert!(dts[1300..].iter().all(|&d| (3018..=3024).contains(&d)));
        }
    }

    #[test]
    fn carry_keeps_the_sum_on_the_sensor_clock() {
        // 1 kHz sensor 0.37 % fast: 996.3 us = 79704 cycles per sample.
        let (dts, mut p) = run(1000, 79_704, 40_000, 20);
        // past the nominal start, 20 s of dt add up to the sensor's time (996.3 us a sample) to 0.01 %
        let m = MIN_SAMPLES as usize;
        assert!(dts[..m - 1].iter().all(|&d| d == 1000));
        let sum: u64 = dts[m..].iter().map(|&d| d as u64).sum();
        let truth = (dts.len() - m) as f64 * 996.3;
        assert!(
            (sum as f64 - truth).abs() < truth * 1e-4,
            "{sum} vs {truth}"
        );
        assert!(
            (p.period_ns() as f64 - 996_300.0).abs() < 100.0,
            "{}",
            p.period_ns()
        );
        // within 1 % of 996.3 us from the first measured sample, within 0.1 % after the first second
        assert!(dts[m..]
            .iter()
            .all(|&d| (d as f64 - 996.3).abs() <= 9.963 + 1.0));
        assert!(dts[1000..].iter().all(|&d| (995..=998).contains(&d)));
        // at a fixed period the carried remainder loses nothing: 100000 dt = 100000 periods
        let q16 = p.period_q16();
        let many: u64 = (0..100_000).map(|_| p.next_dt_us() as u64).sum();
        let exact = 100_000 * q16 / p.cycles_per_us_q16;
        assert!(many.abs_diff(exact) <= 1, "{many} vs {exact}");
    }

    #[test]
    fn a_restart_keeps_what_was_measured() {
        let mut p = SamplePeriod::new(HZ, 3000, 0);
        assert_eq!((p.nominal_us(), p.period_ns()), (3000, 3_000_000));
        assert!(!p.measured());
        p.observe(200 * 241_680 + 1000, 200);
        assert!(p.measured());
        assert!((p.period_ns() as i64 - 3_021_000).abs() < 100);
        // overflow: 50 samples lost, new segment at 260 periods
        let restart = 260 * 241_680;
        assert_eq!(p.expected_samples(restart), 260);
        p.restart(restart);
        assert!(p.measured(), "the old segment still counts");
        p.observe(restart + 10 * 241_680 + 500, 10);
        assert!((p.period_ns() as i64 - 3_021_000).abs() < 100);
        assert_eq!(p.expected_samples(restart + 30 * 241_680 + 7), 30);
    }
}
