//! The sample stream: the MPU-9250 FIFO read in bursts, each sample timed by the sensor's own
//! clock ([`SamplePeriod`]), the AK8963 read when it has a new sample, overflows and stalls
//! detected.
//!
//! One [`Stream::poll`] (the firmware calls it every 2 ms): INT_STATUS (FIFO overflow?),
//! FIFO_COUNT, then every whole sample in one burst from FIFO_R_W, then, if the batch is not
//! empty, the AK8963's ST1 and, when DRDY, its 7 bytes HXL..ST2, attached to the newest sample.

use super::ak8963::{self, MagReading};
use super::bus::I2cBus;
use super::clock::dt_to_wire;
use super::driver::Board;
use super::fifo::{self, MAX_SAMPLES, SAMPLE_BYTES};
use super::mpu9250;
use super::period::SamplePeriod;
use crate::sample::{
    RawSample, FLAG_DT_NOMINAL, FLAG_DT_SATURATED, FLAG_MAG_ABSENT, FLAG_MAG_FRESH,
    FLAG_MAG_OVERFLOW,
};
use crate::status::{Status, StatusCode};

/// A stream stalls when the FIFO receives no sample for this long, ms; the board then restarts.
pub const STALL_MS: u32 = 200;

/// The `arg` of the I2C status sent on a stall (no sample for [`STALL_MS`]).
pub const STALL_ARG: u8 = 1;

/// What one poll found.
#[derive(Debug, Clone)]
pub struct Batch {
    samples: [RawSample; MAX_SAMPLES],
    len: usize,
    /// Samples the sensor produced that were lost to a FIFO overflow (the FIFO was reset). The
    /// firmware skips as many sequence numbers so the receiver sees the gap.
    pub lost: u16,
}

impl Default for Batch {
    fn default() -> Self {
        Self {
            samples: [RawSample::default(); MAX_SAMPLES],
            len: 0,
            lost: 0,
        }
    }
}

impl Batch {
    /// The samples read, oldest first.
    pub fn samples(&self) -> &[RawSample] {
        &self.samples[..self.len]
    }
}

/// A running FIFO stream.
#[derive(Debug, Clone)]
pub struct Stream {
    mpu_addr: u8,
    mag: bool,
    sensors: u8,
    cpu_hz: u32,
    period: SamplePeriod,
    /// Samples read from the FIFO in this segment (since the last FIFO reset).
    seg_read: u64,
    /// Cycle count of the last poll that found a sample, or of the segment start.
    last_sample_at: u64,
    last_mag: MagReading,
    buf: [u8; MAX_SAMPLES * SAMPLE_BYTES],
}

impl Stream {
    /// Empties and starts the FIFO of `board`'s MPU-9250. `now` reads the MCU cycle counter
    /// (64 bits, at `cpu_hz`).
    pub fn start<B: I2cBus>(
        board: &Board,
        bus: &mut B,
        cpu_hz: u32,
        now: &mut impl FnMut() -> u64,
    ) -> Result<Self, Status> {
        let mut s = Self {
            mpu_addr: board.mpu_addr(),
            mag: board.has_mag(),
            sensors: board.sensors(),
            cpu_hz,
            period: SamplePeriod::new(cpu_hz, board.nominal_period_us(), 0),
            seg_read: 0,
            last_sample_at: 0,
            last_mag: MagReading {
                counts: [0; 3],
                overflow: false,
            },
            buf: [0; MAX_SAMPLES * SAMPLE_BYTES],
        };
        fifo::reset_and_enable(bus, s.mpu_addr).map_err(|_| s.i2c_error(s.mpu_addr))?;
        let t = now();
        s.period = SamplePeriod::new(cpu_hz, board.nominal_period_us(), t);
        s.last_sample_at = t;
        Ok(s)
    }

    fn i2c_error(&self, addr: u8) -> Status {
        Status::new(StatusCode::I2cError, 0, addr, self.sensors)
    }

    /// The sample period in use, ns (nominal until [`super::period::MIN_SAMPLES`] samples).
    pub fn period_ns(&self) -> u64 {
        self.period.period_ns()
    }

    /// Reads what the FIFO holds into `batch`. An overflow resets the FIFO (`batch.lost` says how
    /// many samples were due meanwhile; the next sample carries `FLAG_DT_NOMINAL`). Errors: an
    /// I2C failure, or no sample for [`STALL_MS`] (status 7, arg [`STALL_ARG`]).
    pub fn poll<B: I2cBus>(
        &mut self,
        bus: &mut B,
        now: &mut impl FnMut() -> u64,
        batch: &mut Batch,
    ) -> Result<(), Status> {
        batch.len = 0;
        batch.lost = 0;
        let addr = self.mpu_addr;
        let err = |s: &Self| s.i2c_error(addr);
        let overflow = fifo::overflowed(bus, addr).map_err(|_| err(self))?;
        let count = fifo::count(bus, addr).map_err(|_| err(self))?;
        let t = now();
        let n = match fifo::whole_samples(count) {
            Some(n) if !overflow => n,
            _ => {
                let lost = self
                    .period
                    .expected_samples(t)
                    .saturating_sub(self.seg_read);
                batch.lost = lost.min(u16::MAX as u64) as u16;
                fifo::reset_and_enable(bus, addr).map_err(|_| err(self))?;
                let t = now();
                self.period.restart(t);
                self.seg_read = 0;
                self.last_sample_at = t;
                return Ok(());
            }
        };
        if n == 0 {
            self.period.observe(t, self.seg_read);
            let stall_cycles = STALL_MS as u64 * (self.cpu_hz as u64 / 1000);
            if t.saturating_sub(self.last_sample_at) > stall_cycles {
                return Err(Status::new(
                    StatusCode::I2cError,
                    STALL_ARG,
                    addr,
                    self.sensors,
                ));
            }
            return Ok(());
        }
        let bytes = &mut self.buf[..n * SAMPLE_BYTES];
        fifo::read(bus, addr, bytes)
            .map_err(|_| Status::new(StatusCode::I2cError, 0, addr, self.sensors))?;
        self.last_sample_at = t;
        self.period.observe(t, self.seg_read + n as u64);
        let old_mag = self.last_mag;
        for (i, chunk) in self.buf[..n * SAMPLE_BYTES]
            .chunks_exact(SAMPLE_BYTES)
            .enumerate()
        {
            let mut b = [0u8; SAMPLE_BYTES];
            b.copy_from_slice(chunk);
            let (acc, temp, gyr) = mpu9250::parse_burst(&b);
            let (dt, mut flags) = if self.seg_read == 0 {
                (self.period.nominal_us(), FLAG_DT_NOMINAL)
            } else {
                (self.period.next_dt_us(), 0)
            };
            self.seg_read += 1;
            let (dt, saturated) = dt_to_wire(dt);
            if saturated {
                flags |= FLAG_DT_SATURATED;
            }
            let mag = if self.mag {
                if old_mag.overflow {
                    flags |= FLAG_MAG_OVERFLOW;
                }
                old_mag.counts
            } else {
                flags |= FLAG_MAG_ABSENT;
                [0; 3]
            };
            batch.samples[i] = RawSample {
                dt_us: dt,
                acc,
                gyr,
                mag,
                temp,
                flags,
            };
        }
        batch.len = n;
        if self.mag {
            let m = ak8963::read_if_ready(bus).map_err(|_| self.i2c_error(ak8963::ADDRESS))?;
            if let Some(m) = m {
                self.last_mag = m;
                let newest = &mut batch.samples[n - 1];
                newest.mag = m.counts;
                newest.flags &= !FLAG_MAG_OVERFLOW;
                newest.flags |= FLAG_MAG_FRESH | if m.overflow { FLAG_MAG_OVERFLOW } else { 0 };
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::super::driver::BoardSettings;
    use super::super::period::MIN_SAMPLES;
    use super::super::sim::{Sim, SimDelay, AK_PERIOD};
    use super::*;
    use core::cell::Cell;
    use std::vec::Vec;

    const HZ: u32 = 80_000_000;
    /// One 2 ms poll interval, cycles.
    const POLL: u64 = 160_000;

    struct Run {
        frames: Vec<RawSample>,
        /// (batch length, index of the fresh-magnetometer sample in it)
        fresh_at: Vec<(usize, usize)>,
        lost: Vec<(usize, u16)>,
    }

    fn poll_for(
        stream: &mut Stream,
        bus: &mut Sim,
        clock: &Cell<u64>,
        polls: usize,
        run: &mut Run,
    ) -> Result<(), Status> {
        let mut batch = Batch::default();
        let mut now = || clock.get();
        for _ in 0..polls {
            clock.set(clock.get() + POLL);
            stream.poll(bus, &mut now, &mut batch)?;
            let s = batch.samples();
            for (i, f) in s.iter().enumerate() {
                if f.mag_fresh() {
                    run.fresh_at.push((s.len(), i));
                }
            }
            if batch.lost > 0 {
                run.lost.push((run.frames.len(), batch.lost));
            }
            run.frames.extend_from_slice(s);
        }
        Ok(())
    }

    fn started(clock: &Cell<u64>, baud: u32, period: u64) -> (Sim<'_>, Stream) {
        let mut bus = Sim::full(clock);
        bus.period = period;
        let settings = BoardSettings::for_baud(baud, [0, 1, 0]);
        let (board, _) = Board::start(&mut bus, &mut SimDelay(clock, 0), settings).unwrap();
        let stream = Stream::start(&board, &mut bus, HZ, &mut || clock.get()).unwrap();
        (bus, stream)
    }

    fn new_run() -> Run {
        Run {
            frames: Vec::new(),
            fresh_at: Vec::new(),
            lost: Vec::new(),
        }
    }

    #[test]
    fn fifo_is_reset_then_started_with_the_bypass_kept() {
        let clock = Cell::new(0);
        let (bus, _) = started(&clock, 115_200, 240_000);
        let mpu: Vec<(u8, u8)> = bus
            .writes
            .iter()
            .filter(|w| w.0 == 0x68 && [0x23, 0x6A].contains(&w.1))
            .map(|w| (w.1, w.2))
            .collect();
        assert_eq!(
            &mpu[mpu.len() - 4..],
            &[(0x23, 0x00), (0x6A, 0x04), (0x6A, 0x40), (0x23, 0xF8)]
        );
        assert!(
            mpu.iter().all(|&(r, v)| r != 0x6A || v & 0x20 == 0),
            "I2C_MST_EN never set"
        );
    }

    #[test]
    fn every_sample_at_333_hz_timed_by_a_sensor_0_7_percent_slow() {
        let clock = Cell::new(0);
        // 3021 us instead of the nominal 3000 us.
        let (mut bus, mut stream) = started(&clock, 115_200, 241_680);
        let t0 = clock.get();
        let mut run = new_run();
        poll_for(&mut stream, &mut bus, &clock, 5000, &mut run).unwrap(); // 10 s and bus time
        let f = &run.frames;
        assert!(
            bus.produced - f.len() as u64 <= 1,
            "every sample read (one may be in flight)"
        );
        let due = (clock.get() - t0) / 241_680;
        assert!(due.abs_diff(f.len() as u64) <= 1, "{} of {due}", f.len());
        for (i, s) in f.iter().enumerate() {
            assert_eq!(
                (s.acc[0], s.gyr[0], s.temp),
                (i as i16, (3 * i) as i16, 3339)
            );
        }
        assert_eq!(
            (f[0].dt_us, f[0].flags & FLAG_DT_NOMINAL),
            (3000, FLAG_DT_NOMINAL)
        );
        assert!(f[1..].iter().all(|s| !s.dt_nominal()));
        assert!(f[1..MIN_SAMPLES as usize - 4]
            .iter()
            .all(|s| s.dt_us == 3000));
        for s in &f[MIN_SAMPLES as usize..] {
            assert!((s.dt_us as i32 - 3021).abs() <= 31, "{} us", s.dt_us);
        }
        assert!(f[1000..].iter().all(|s| (3018..=3024).contains(&s.dt_us)));
        let late: u64 = f[1000..].iter().map(|s| s.dt_us as u64).sum();
        let n = (f.len() - 1000) as u64;
        assert!(
            late.abs_diff(n * 3021) <= n * 3021 / 2000,
            "{late} vs {}",
            n * 3021
        );
        assert!((stream.period_ns() as i64 - 3_021_000).abs() < 2_000);
        // The AK8963 at 100 Hz: one fresh triple per 10 ms, always on the newest sample of its poll.
        let fresh = run.fresh_at.len() as u64;
        let seconds = clock.get() / HZ as u64;
        assert!(
            fresh.abs_diff(clock.get() / AK_PERIOD) <= 2 * seconds,
            "{fresh}"
        );
        assert!(run.fresh_at.iter().all(|&(len, i)| i == len - 1));
        assert!(f.iter().all(|s| s.flags & FLAG_MAG_ABSENT == 0));
        assert!(run.lost.is_empty());
    }

    #[test]
    fn every_sample_at_1_khz_timed_by_a_sensor_0_37_percent_fast() {
        let clock = Cell::new(0);
        // 996.3 us instead of 1000 us.
        let (mut bus, mut stream) = started(&clock, 921_600, 79_704);
        let mut run = new_run();
        poll_for(&mut stream, &mut bus, &clock, 2500, &mut run).unwrap(); // 5 s and bus time
        let f = &run.frames;
        assert!(bus.produced - f.len() as u64 <= 1);
        assert!(f.len() > 5000);
        assert!(f.iter().enumerate().all(|(i, s)| s.acc[0] == i as i16));
        assert_eq!(f[0].dt_us, 1000);
        for s in &f[MIN_SAMPLES as usize..] {
            assert!(
                (s.dt_us as f64 - 996.3).abs() <= 9.963 + 1.0,
                "{} us",
                s.dt_us
            );
        }
        let late: u64 = f[2000..].iter().map(|s| s.dt_us as u64).sum();
        let expect = (f.len() - 2000) as f64 * 996.3;
        assert!(
            (late as f64 - expect).abs() < expect * 0.001,
            "{late} vs {expect}"
        );
    }

    #[test]
    fn an_overflow_resets_the_fifo_counts_the_loss_and_flags_the_restart() {
        let clock = Cell::new(0);
        let (mut bus, mut stream) = started(&clock, 115_200, 241_680);
        let mut run = new_run();
        poll_for(&mut stream, &mut bus, &clock, 500, &mut run).unwrap(); // 1 s
        let before = run.frames.len();
        let produced_before = before as u64;
        // The firmware is away for 150 ms: the 36-sample FIFO (109 ms) overflows.
        clock.set(clock.get() + 150 * 80_000);
        poll_for(&mut stream, &mut bus, &clock, 1, &mut run).unwrap();
        assert_eq!(run.frames.len(), before, "the torn FIFO is thrown away");
        let (at, lost) = run.lost[0];
        assert_eq!(at, before);
        // samples made before the FIFO reset, none read
        let really_lost = bus.produced - produced_before;
        assert!(
            (lost as u64).abs_diff(really_lost) <= 1,
            "{lost} vs {really_lost}"
        );
        poll_for(&mut stream, &mut bus, &clock, 500, &mut run).unwrap();
        let first = run.frames[before];
        assert!(first.dt_nominal());
        assert_eq!(first.dt_us, 3000);
        assert_eq!(
            first.acc[0] as u64,
            bus.produced - (run.frames.len() - before) as u64
        );
        // The measured period survived the reset: the very next frames are on 3021 us.
        assert!(run.frames[before + 1..]
            .iter()
            .all(|s| (3015..=3027).contains(&s.dt_us) && !s.dt_nominal()));
        assert_eq!(run.lost.len(), 1);
    }

    #[test]
    fn no_sample_for_200_ms_is_a_stall() {
        let clock = Cell::new(0);
        let (mut bus, mut stream) = started(&clock, 115_200, 240_000);
        bus.frozen = true;
        let t0 = clock.get();
        let mut run = new_run();
        let e = poll_for(&mut stream, &mut bus, &clock, 200, &mut run).unwrap_err();
        let ms = (clock.get() - t0) / 80_000;
        assert!((200..=204).contains(&ms), "stalled after {ms} ms");
        assert_eq!(
            (e.kind(), e.arg, e.addr),
            (Some(StatusCode::I2cError), STALL_ARG, 0x68)
        );
        assert!(run.frames.is_empty());
    }

    #[test]
    fn without_the_magnetometer_frames_say_so_and_a_bus_failure_is_a_status() {
        let clock = Cell::new(0);
        let mut bus = Sim::full(&clock);
        bus.ak = None;
        let settings = BoardSettings::for_baud(115_200, [0, 1, 0]);
        let (board, _) = Board::start(&mut bus, &mut SimDelay(&clock, 0), settings).unwrap();
        let mut stream = Stream::start(&board, &mut bus, HZ, &mut || clock.get()).unwrap();
        let mut run = new_run();
        poll_for(&mut stream, &mut bus, &clock, 100, &mut run).unwrap();
        assert!(run.frames.len() > 60);
        assert!(run
            .frames
            .iter()
            .all(|s| s.flags & !FLAG_DT_NOMINAL == FLAG_MAG_ABSENT && s.mag == [0; 3]));
        bus.fail_after = Some(bus.transfers);
        let e = poll_for(&mut stream, &mut bus, &clock, 1, &mut run).unwrap_err();
        assert_eq!(
            (e.kind(), e.arg, e.addr, e.sensors),
            (Some(StatusCode::I2cError), 0, 0x68, 5)
        );
    }
}
