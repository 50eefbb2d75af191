//! What the page would show, compared with the models' truth. Every failed comparison is a
//! sentence in [`Report::failures`]; [`Report::summary`] gives the numbers.

use std::collections::HashMap;

use imu_wire::config::SENSOR_BMP280;
use imu_wire::sample::{FLAG_MAG_ABSENT, FLAG_MAG_FRESH};
use imu_wire::{RawSample, StatusCode};

use crate::harness::Run;
use crate::stream::{is_warning, Decoded, Item, FLAG_DT_NOMINAL};

/// Largest per-frame dt error, relative to the true sample period.
pub const DT_TOLERANCE: f64 = 0.01;
/// Largest barometer error, Pa.
pub const BARO_TOLERANCE_PA: f64 = 1.0;
/// Streaming must resume within this long after the MPU-9250 comes back, s.
pub const RECOVERY_S: f64 = 1.0;

/// What a scenario should look like on the page.
#[derive(Debug, Clone, PartialEq)]
pub struct Expect {
    /// The board streams samples (false: the MPU-9250 is missing or wrong).
    pub streams: bool,
    /// Config frame: sample rate, Hz.
    pub rate_hz: u16,
    /// Config frame: baud, bit/s.
    pub baud: u32,
    /// Config frame: `SENSOR_*` bits.
    pub sensors: u8,
    /// Statuses the board must send (code, arg, addr), each with its sentence.
    pub statuses: Vec<(StatusCode, u8, u8)>,
    /// Statuses allowed besides those (code): the transient ones of a fault scenario.
    pub allowed: Vec<StatusCode>,
    /// The MPU-9250 leaves and comes back: a second stream must start within [`RECOVERY_S`].
    pub recovery: bool,
    /// The MPU-9250 never has data: no data frame, a stall status instead (a config frame is
    /// optional: the firmware may send it with the first sample).
    pub no_data: bool,
}

impl Expect {
    /// A healthy board with `sensors` streaming at `baud`.
    pub fn streaming(baud: u32, sensors: u8) -> Self {
        Self {
            streams: true,
            rate_hz: if baud >= 921_600 { 1000 } else { 333 },
            baud,
            sensors,
            statuses: Vec::new(),
            allowed: Vec::new(),
            recovery: false,
            no_data: false,
        }
    }
}

/// The outcome of one run's checks.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Every failed comparison, as a sentence.
    pub failures: Vec<String>,
    /// Data frames.
    pub data_frames: usize,
    /// Config frames.
    pub config_frames: usize,
    /// Status frames.
    pub status_frames: usize,
    /// Barometer frames.
    pub baro_frames: usize,
    /// Data frames whose dt was checked.
    pub dt_checked: usize,
    /// Largest |dt - true period| / true period over the checked frames.
    pub dt_max_rel: f64,
    /// Mean of |dt - true period| / true period.
    pub dt_mean_rel: f64,
    /// Fresh magnetometer triples.
    pub mag_fresh: usize,
    /// Largest barometer error, Pa.
    pub baro_max_err_pa: f64,
    /// Emulated s per wall s.
    pub speed: f64,
    /// Runs of data frames (streams).
    pub runs: usize,
}

impl Report {
    fn fail(&mut self, s: String) {
        if self.failures.len() < 40 {
            self.failures.push(s);
        }
    }

    /// One line of numbers.
    pub fn summary(&self) -> String {
        format!(
            "{} data, {} config, {} status, {} baro frames; {} runs; dt checked {} max err {:.3} % mean {:.3} %; {} fresh mag; baro max err {:.3} Pa; {:.2} emulated s/wall s",
            self.data_frames,
            self.config_frames,
            self.status_frames,
            self.baro_frames,
            self.runs,
            self.dt_checked,
            100.0 * self.dt_max_rel,
            100.0 * self.dt_mean_rel,
            self.mag_fresh,
            self.baro_max_err_pa,
            self.speed
        )
    }
}

fn key(r: &RawSample) -> [i16; 7] {
    [
        r.acc[0], r.acc[1], r.acc[2], r.temp, r.gyr[0], r.gyr[1], r.gyr[2],
    ]
}

/// Runs every comparison of `run` against `expect`.
pub fn check(run: &Run, expect: &Expect) -> Report {
    let d = Decoded::new(&run.stream);
    let t = &run.truth;
    let mut rep = Report {
        data_frames: d.data().count(),
        config_frames: d.configs().count(),
        status_frames: d.statuses().count(),
        baro_frames: d.baros().count(),
        speed: t.emulator.emulated_s / t.emulator.wall_s.max(1e-9),
        ..Report::default()
    };
    if let Some(f) = &t.fault {
        rep.fail(format!("the firmware stopped: {f}"));
    }
    if run.stream.is_empty() {
        rep.fail("the UART sent nothing: the page would show no frame at all".to_string());
    }
    let st = &d.stats;
    if st.crc_failures + st.seq_gaps + st.garbage_bytes + st.invalid_frames + st.unknown_frames > 0
    {
        rep.fail(format!(
            "stream not clean: {} CRC failures, {} sequence gaps ({} frames lost), {} garbage bytes, {} invalid and {} unknown frames",
            st.crc_failures, st.seq_gaps, st.frames_lost, st.garbage_bytes, st.invalid_frames, st.unknown_frames
        ));
    }
    check_configs(&d, expect, &mut rep);
    check_statuses(&d, expect, &mut rep);
    if expect.streams && !expect.no_data {
        check_samples(&d, run, expect, &mut rep);
        check_mag(&d, run, &mut rep);
    } else if rep.data_frames > 0 {
        rep.fail(format!(
            "{} data frames from a board that has no samples to send",
            rep.data_frames
        ));
    }
    check_baro(&d, run, expect, &mut rep);
    rep
}

fn check_configs(d: &Decoded, e: &Expect, rep: &mut Report) {
    if !e.streams {
        if rep.config_frames > 0 {
            rep.fail(format!(
                "{} config frames from a board whose MPU-9250 is missing or wrong",
                rep.config_frames
            ));
        }
        return;
    }
    if rep.config_frames == 0 && !e.no_data {
        rep.fail("no config frame: the page cannot show the board's rate and sensors".to_string());
    }
    for (i, c) in d.configs().enumerate() {
        if c.sample_rate_hz != e.rate_hz || c.baud != e.baud || c.sensors != e.sensors {
            rep.fail(format!(
                "config frame {i}: rate {} Hz, baud {}, sensors 0x{:02X}; expected {} Hz, {}, 0x{:02X}",
                c.sample_rate_hz, c.baud, c.sensors, e.rate_hz, e.baud, e.sensors
            ));
            break;
        }
    }
}

fn check_statuses(d: &Decoded, e: &Expect, rep: &mut Report) {
    for (code, arg, addr) in &e.statuses {
        let found = d
            .statuses()
            .find(|s| s.kind() == Some(*code) && s.arg == *arg && s.addr == *addr);
        match found {
            None => rep.fail(format!(
                "no status {code:?} (arg 0x{arg:02X}, addr 0x{addr:02X}): the page would not say \"{}\"",
                code.message()
            )),
            Some(s) if s.message() != code.message() => rep.fail(format!(
                "status {code:?} reads \"{}\", expected \"{}\"",
                s.message(),
                code.message()
            )),
            Some(_) => {}
        }
    }
    for s in d.statuses() {
        let expected = e
            .statuses
            .iter()
            .any(|(c, a, ad)| s.kind() == Some(*c) && s.arg == *a && s.addr == *ad);
        let allowed = s.kind().is_some_and(|k| {
            e.allowed.contains(&k)
                || (k == StatusCode::Ok
                    && e.streams
                    && e.statuses.iter().all(|(c, _, _)| !c.is_fatal()))
        });
        if !expected && !allowed {
            rep.fail(format!(
                "unexpected status code {} (arg 0x{:02X}, addr 0x{:02X}): the page would say \"{}\"",
                s.code,
                s.arg,
                s.addr,
                s.message()
            ));
            break;
        }
    }
    // "streaming" must be followed by samples before the next status (a stall restart must not
    // announce a stream it does not have).
    let mut pending_ok = false;
    for (i, item) in d.items.iter().enumerate() {
        match item {
            Item::Status(s) if s.kind() == Some(StatusCode::Ok) => pending_ok = true,
            Item::Status(s) if pending_ok && !is_warning(s) => {
                rep.fail(format!(
                    "frame {i}: status \"{}\" follows \"{}\" with no sample between: the page would announce a stream that never came",
                    s.message(),
                    StatusCode::Ok.message()
                ));
                pending_ok = false;
            }
            Item::Data(_) => pending_ok = false,
            _ => {}
        }
    }
}

fn check_samples(d: &Decoded, run: &Run, e: &Expect, rep: &mut Report) {
    let t = &run.truth;
    let index: HashMap<[i16; 7], usize> = t
        .mpu9250
        .samples
        .iter()
        .enumerate()
        .map(|(i, s)| ([s.2, s.3, s.4, s.5, s.6, s.7, s.8], i))
        .collect();
    let runs = d.runs();
    rep.runs = runs.len();
    if runs.is_empty() {
        rep.fail("no data frame: the page would show no sample".to_string());
        return;
    }
    if !e.recovery && runs.len() != 1 {
        rep.fail(format!(
            "{} streams where one was expected: the stream restarted {} times",
            runs.len(),
            runs.len() - 1
        ));
    }
    let mut last_pos: Option<usize> = None;
    let mut errs = Vec::new();
    let mut reported_dt = 0;
    let mut first_after_back: Option<f64> = None;
    for (ri, r) in runs.iter().enumerate() {
        let mut prev: Option<usize> = None;
        for (fi, s) in r.iter().enumerate() {
            let Some(&pos) = index.get(&key(s)) else {
                rep.fail(format!(
                    "stream {ri} frame {fi}: acc {:?} temp {} gyr {:?} is no sample the MPU-9250 model took",
                    s.acc, s.temp, s.gyr
                ));
                return;
            };
            if let Some(p) = prev {
                if pos != p + 1 {
                    rep.fail(format!(
                        "stream {ri} frame {fi}: sample {} follows sample {}: {} samples lost or repeated",
                        t.mpu9250.samples[pos].0,
                        t.mpu9250.samples[p].0,
                        pos as i64 - p as i64 - 1
                    ));
                    return;
                }
            } else if let Some(l) = last_pos {
                if pos <= l {
                    rep.fail(format!(
                        "stream {ri} starts with sample {} at or before the last one sent ({})",
                        t.mpu9250.samples[pos].0, t.mpu9250.samples[l].0
                    ));
                }
            }
            let sample_t = t.mpu9250.samples[pos].1;
            if let Some(back) = t.back_s {
                if sample_t > back && first_after_back.is_none() {
                    first_after_back = Some(sample_t);
                }
            }
            let flagged = s.flags & FLAG_DT_NOMINAL != 0;
            let first = fi == 0;
            if !(first && flagged) {
                let true_dt = if first { None } else { t.mpu_interval_s(pos) };
                match true_dt {
                    Some(td) => {
                        let rel = (s.dt_us as f64 * 1e-6 - td).abs() / td;
                        errs.push(rel);
                        if rel > DT_TOLERANCE && reported_dt < 3 {
                            reported_dt += 1;
                            rep.fail(format!(
                                "stream {ri} frame {fi}: dt {} us for a true interval of {:.1} us ({:+.2} %)",
                                s.dt_us,
                                td * 1e6,
                                100.0 * (s.dt_us as f64 * 1e-6 - td) / td
                            ));
                        }
                    }
                    None => {
                        rep.fail(format!(
                            "stream {ri} frame 0: dt {} us is not flagged as the first of a stream (flags 0x{:02X}): the page would integrate it",
                            s.dt_us, s.flags
                        ));
                    }
                }
            }
            prev = Some(pos);
            last_pos = Some(pos);
        }
    }
    let off = errs.iter().filter(|&&e| e > DT_TOLERANCE).count();
    if off > 0 {
        rep.fail(format!(
            "{off} of {} frames have dt more than {} % off the true sample interval (worst {:.2} %)",
            errs.len(),
            100.0 * DT_TOLERANCE,
            100.0 * errs.iter().cloned().fold(0.0, f64::max)
        ));
    }
    rep.dt_checked = errs.len();
    rep.dt_max_rel = errs.iter().cloned().fold(0.0, f64::max);
    rep.dt_mean_rel = if errs.is_empty() {
        0.0
    } else {
        errs.iter().sum::<f64>() / errs.len() as f64
    };
    if e.recovery {
        let back = t.back_s.unwrap_or(f64::INFINITY);
        match first_after_back {
            None => rep.fail(format!(
                "no sample after the MPU-9250 came back at {back:.1} s: the board never recovered"
            )),
            Some(ts) if ts > back + RECOVERY_S => rep.fail(format!(
                "the first sample after the MPU-9250 came back at {back:.1} s was taken at {ts:.3} s: more than {RECOVERY_S} s"
            )),
            Some(_) => {}
        }
    }
}

fn check_mag(d: &Decoded, run: &Run, rep: &mut Report) {
    let t = &run.truth;
    if !t.ak8963.present {
        if let Some((i, s)) = d
            .data()
            .enumerate()
            .find(|(_, s)| s.flags & FLAG_MAG_ABSENT == 0)
        {
            rep.fail(format!(
                "data frame {i}: flags 0x{:02X} without MAG_ABSENT on a board without AK8963",
                s.flags
            ));
        }
        return;
    }
    let index: HashMap<[i16; 3], usize> = t
        .ak8963
        .samples
        .iter()
        .enumerate()
        .map(|(i, s)| ([s.2, s.3, s.4], i))
        .collect();
    for (ri, r) in d.runs().iter().enumerate() {
        let mut prev: Option<usize> = None;
        for (fi, s) in r.iter().enumerate() {
            if s.flags & FLAG_MAG_FRESH == 0 {
                continue;
            }
            rep.mag_fresh += 1;
            let Some(&pos) = index.get(&s.mag) else {
                rep.fail(format!(
                    "stream {ri} frame {fi}: fresh magnetometer triple {:?} is no AK8963 sample",
                    s.mag
                ));
                return;
            };
            if let Some(p) = prev {
                if pos != p + 1 {
                    rep.fail(format!(
                        "stream {ri} frame {fi}: AK8963 sample {} follows {}: {} magnetometer samples lost or repeated",
                        t.ak8963.samples[pos].0,
                        t.ak8963.samples[p].0,
                        pos as i64 - p as i64 - 1
                    ));
                    return;
                }
            }
            prev = Some(pos);
        }
    }
    if rep.data_frames > 200 && rep.mag_fresh == 0 {
        rep.fail("no fresh magnetometer triple: the AK8963 was never read".to_string());
    }
}

fn check_baro(d: &Decoded, run: &Run, e: &Expect, rep: &mut Report) {
    let t = &run.truth;
    let wants = e.sensors & SENSOR_BMP280 != 0 && e.streams;
    if !wants {
        if rep.baro_frames > 0 {
            rep.fail(format!(
                "{} barometer frames from a board without a BMP280",
                rep.baro_frames
            ));
        }
        return;
    }
    let truth_pa = t.bmp280.pressure_pa.unwrap_or(f64::NAN);
    if rep.baro_frames == 0 && !e.no_data {
        rep.fail("no barometer frame: the page would show no pressure".to_string());
    }
    let mut bad = 0;
    for (i, b) in d.baros().enumerate() {
        let err = (b.pressure_pa() - truth_pa).abs();
        rep.baro_max_err_pa = rep.baro_max_err_pa.max(err);
        if err.is_nan() || err > BARO_TOLERANCE_PA {
            bad += 1;
            if bad <= 2 {
                rep.fail(format!(
                    "barometer frame {i}: {:.2} Pa for a true {:.2} Pa",
                    b.pressure_pa(),
                    truth_pa
                ));
            }
        }
    }
}
