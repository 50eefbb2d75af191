//! The link: runs `imu_wire::Decoder` over byte chunks from any source and turns its events into
//! [`SourceEvent`]s (SI samples with a running time, config, the board's status frames, link statistics), and keeps the
//! recording while recording is on. A disconnect does not clear it.

use super::{LinkStats, SourceEvent};
use imu_core::{Recording, Sample};
use imu_wire::{Config, Decoder, Event, RawSample, SiSample};
use nalgebra::Vector3;

/// Samples used for the rate estimate (board time).
const RATE_WINDOW: usize = 256;

/// Data frames held while the stream has sent no config frame (the board sends one a second: 1000 frames at
/// its fastest rate); beyond this many the protocol's default ranges are assumed.
const PENDING_CAP: usize = 4096;

/// The ranges a decoder assumes before a config frame (`Config::default`): "+-2 g, +-250 deg/s".
fn default_ranges() -> String {
    let c = Config::default();
    format!(
        "+-{} g, +-{} deg/s",
        c.accel_range.full_scale_g(),
        c.gyro_range.full_scale_dps()
    )
}

/// Decoder + clock + recorder for one connection.
pub struct Link {
    decoder: Decoder,
    /// Board time of the last sample, s (sum of the frames' dt).
    t_s: f64,
    recent_t: std::collections::VecDeque<f64>,
    last_mag: Option<[f64; 3]>,
    mag_overflows: u64,
    recording: Recording,
    recording_on: bool,
    /// Data frames that came before the stream's first config frame, as counts: their ranges are not known
    /// until it arrives (the firmware streams +-16 g / +-2000 deg/s, the protocol's default is the chip's
    /// power-on +-2 g / +-250 deg/s), so they are converted then, none lost and none mis-scaled.
    pending: Vec<RawSample>,
    /// A config frame arrived, or `PENDING_CAP` frames came without one (the default ranges assumed).
    ranges_known: bool,
}

impl Default for Link {
    fn default() -> Self {
        Link::new()
    }
}

impl Link {
    pub fn new() -> Self {
        Link {
            decoder: Decoder::new(),
            t_s: 0.0,
            recent_t: std::collections::VecDeque::with_capacity(RATE_WINDOW),
            last_mag: None,
            mag_overflows: 0,
            recording: Recording::default(),
            recording_on: false,
            pending: Vec::new(),
            ranges_known: false,
        }
    }

    /// Starts a new recording (the previous one is dropped).
    pub fn start_recording(&mut self) {
        self.recording = Recording::default();
        self.recording_on = true;
    }

    /// Stops recording and returns what was recorded (also kept, see [`Link::recording`]).
    pub fn stop_recording(&mut self) -> Recording {
        self.recording_on = false;
        self.recording.clone()
    }

    pub fn is_recording(&self) -> bool {
        self.recording_on
    }

    /// The recording so far (kept after a stop or a disconnect until the next `start_recording`).
    pub fn recording(&self) -> &Recording {
        &self.recording
    }

    /// The board configuration in force (the firmware default until a config frame arrives).
    pub fn config(&self) -> &Config {
        self.decoder.active_config()
    }

    /// The statistics so far.
    pub fn stats(&self) -> LinkStats {
        let s = self.decoder.stats();
        let rate_hz = match (self.recent_t.front(), self.recent_t.back()) {
            (Some(a), Some(b)) if b > a => (self.recent_t.len() - 1) as f64 / (b - a),
            _ => 0.0,
        };
        LinkStats {
            bytes: s.bytes,
            frames: s.data_frames,
            text_samples: s.text_samples,
            crc_errors: s.crc_failures,
            resyncs: s.resyncs,
            gaps: s.seq_gaps,
            frames_lost: s.frames_lost,
            garbage_bytes: s.garbage_bytes,
            mag_overflows: self.mag_overflows,
            rate_hz,
        }
    }

    /// Decodes `bytes` and emits, in order: status and config events as they come, then one `Samples` with
    /// every sample of the chunk (if any), then one `Stats`.
    pub fn feed(&mut self, bytes: &[u8], emit: &mut dyn FnMut(SourceEvent)) {
        let mut events = Vec::new();
        self.decoder.feed(bytes, |e| events.push(e));
        self.handle(events, emit);
    }

    /// Flushes a partial line or frame at the end of a stream (a file, a closed port).
    pub fn finish(&mut self, emit: &mut dyn FnMut(SourceEvent)) {
        let mut events = Vec::new();
        self.decoder.finish(|e| events.push(e));
        let mut samples = self.handle_events(events, emit);
        if !self.pending.is_empty() {
            emit(SourceEvent::Status(format!(
                "the stream ended without a config frame: its {} samples are read with the protocol's \
                 default ranges ({}), which may not be the board's",
                self.pending.len(),
                default_ranges()
            )));
            self.release_pending(&Config::default(), &mut samples);
        }
        self.deliver(samples, emit);
    }

    fn handle(&mut self, events: Vec<Event>, emit: &mut dyn FnMut(SourceEvent)) {
        let samples = self.handle_events(events, emit);
        self.deliver(samples, emit);
    }

    /// The pending frames converted with `config`, in order, into `samples`.
    fn release_pending(&mut self, config: &Config, samples: &mut Vec<Sample>) {
        self.ranges_known = true;
        for raw in std::mem::take(&mut self.pending) {
            if let Some(s) = self.sample(&config.to_si(&raw)) {
                samples.push(s);
            }
        }
    }

    fn handle_events(
        &mut self,
        events: Vec<Event>,
        emit: &mut dyn FnMut(SourceEvent),
    ) -> Vec<Sample> {
        let mut samples = Vec::new();
        for e in events {
            match e {
                Event::Data { raw, .. } if !self.ranges_known => {
                    self.pending.push(raw);
                    if self.pending.len() >= PENDING_CAP {
                        emit(SourceEvent::Status(format!(
                            "no config frame in the stream's first {PENDING_CAP} frames: read with the \
                             protocol's default ranges ({}) until one arrives",
                            default_ranges()
                        )));
                        self.release_pending(&Config::default(), &mut samples);
                    }
                }
                Event::Data { si, .. } | Event::Text(si) => {
                    if let Some(s) = self.sample(&si) {
                        samples.push(s);
                    }
                }
                Event::Config { config, .. } => {
                    self.release_pending(&config, &mut samples);
                    emit(SourceEvent::Config(config));
                }
                Event::Status { status, .. } => emit(SourceEvent::Board(status)),
                Event::Baro { .. } => {}
            }
        }
        samples
    }

    /// Records `samples` (when recording) and emits them, then the statistics.
    fn deliver(&mut self, samples: Vec<Sample>, emit: &mut dyn FnMut(SourceEvent)) {
        if self.recording_on {
            for s in &samples {
                if let Err(e) = self.recording.push(*s) {
                    emit(SourceEvent::Status(format!(
                        "a sample was not recorded: {e}"
                    )));
                }
            }
        }
        if !samples.is_empty() {
            emit(SourceEvent::Samples(samples));
        }
        emit(SourceEvent::Stats(self.stats()));
    }

    fn sample(&mut self, si: &SiSample) -> Option<Sample> {
        // Text lines have no timing: use the configured rate.
        let dt = si
            .dt_s
            .unwrap_or_else(|| 1.0 / f64::from(self.config().sample_rate_hz.max(1)));
        if !(dt.is_finite() && dt > 0.0) {
            return None;
        }
        self.t_s += dt;
        if self.recent_t.len() == RATE_WINDOW {
            self.recent_t.pop_front();
        }
        self.recent_t.push_back(self.t_s);
        // An overflowed magnetometer triple is not a measurement: repeat the last good one so the column stays whole.
        let mag = match si.mag {
            Some(m) if si.mag_overflow => {
                self.mag_overflows += 1;
                self.last_mag.or(Some(m))
            }
            Some(m) => {
                self.last_mag = Some(m);
                Some(m)
            }
            None => None,
        };
        Some(Sample {
            t_s: self.t_s,
            acc: Some(Vector3::from(si.acc)),
            gyr: Some(Vector3::from(si.gyr)),
            mag: mag.map(Vector3::from),
            temp_c: si.temp_c,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use imu_wire::Encoder;

    fn frames(n: usize, dt_s: f64) -> Vec<u8> {
        let cfg = Config::default();
        let mut enc = Encoder::new();
        let mut out = Vec::new();
        let mut buf = [0u8; imu_wire::MAX_FRAME];
        let k = enc.config(&cfg, &mut buf).unwrap();
        out.extend_from_slice(&buf[..k]);
        for i in 0..n {
            let si = SiSample {
                dt_s: Some(dt_s),
                acc: [0.0, 0.0, 9.80665],
                gyr: [0.01 * i as f64, 0.0, 0.0],
                mag: Some([20.0, -5.0, 40.0]),
                mag_fresh: true,
                mag_overflow: false,
                temp_c: Some(25.0),
            };
            let k = enc.data_si(&cfg, &si, &mut buf).unwrap();
            out.extend_from_slice(&buf[..k]);
        }
        out
    }

    #[test]
    fn decodes_in_odd_chunks_with_time_rate_and_recording() {
        let bytes = frames(400, 0.005);
        let mut link = Link::new();
        link.start_recording();
        let mut n = 0;
        let mut configs = 0;
        for chunk in bytes.chunks(7) {
            link.feed(chunk, &mut |e| match e {
                SourceEvent::Samples(s) => n += s.len(),
                SourceEvent::Config(_) => configs += 1,
                _ => {}
            });
        }
        assert_eq!((n, configs), (400, 1));
        let st = link.stats();
        assert_eq!((st.frames, st.crc_errors, st.gaps), (400, 0, 0));
        assert!((st.rate_hz - 200.0).abs() < 1.0, "rate {}", st.rate_hz);
        let rec = link.stop_recording();
        assert_eq!(rec.len(), 400);
        assert!((rec.t_s[399] - 2.0).abs() < 1e-3, "t {}", rec.t_s[399]);
        let acc = rec.acc().unwrap()[10];
        assert!((acc.z - 9.80665).abs() < 0.01, "acc {acc:?}");
        assert!((rec.mag().unwrap()[0] - Vector3::new(20.0, -5.0, 40.0)).norm() < 0.5);
    }

    /// Connected mid-stream: frames before the board's first config frame are held as counts and read with
    /// the ranges it then names (the firmware's +-16 g / +-2000 deg/s, not the protocol's default +-2 g /
    /// +-250 deg/s, which would read them 8 times too small); a stream that never names them is read with the
    /// default at its end, and says so.
    #[test]
    fn frames_before_the_first_config_wait_for_its_ranges() {
        use imu_wire::{AccelRange, GyroRange};
        let cfg = Config {
            accel_range: AccelRange::G16,
            gyro_range: GyroRange::Dps2000,
            ..Config::default()
        };
        let mut enc = Encoder::new();
        let mut buf = [0u8; imu_wire::MAX_FRAME];
        let data = |enc: &mut Encoder, buf: &mut [u8], i: usize| {
            let si = SiSample {
                dt_s: Some(0.005),
                acc: [1.0, -2.0, 9.80665],
                gyr: [0.5, 0.01 * i as f64, -1.0],
                mag: Some([20.0, -5.0, 40.0]),
                mag_fresh: true,
                mag_overflow: false,
                temp_c: Some(25.0),
            };
            let k = enc.data_si(&cfg, &si, buf).unwrap();
            buf[..k].to_vec()
        };
        let mut bytes = Vec::new();
        for i in 0..30 {
            bytes.extend(data(&mut enc, &mut buf, i));
        }
        let k = enc.config(&cfg, &mut buf).unwrap();
        bytes.extend_from_slice(&buf[..k]);
        for i in 30..60 {
            bytes.extend(data(&mut enc, &mut buf, i));
        }
        let mut link = Link::new();
        link.start_recording();
        let mut statuses = Vec::new();
        for chunk in bytes.chunks(11) {
            link.feed(chunk, &mut |e| {
                if let SourceEvent::Status(m) = e {
                    statuses.push(m)
                }
            });
        }
        let rec = link.stop_recording();
        assert_eq!(rec.len(), 60, "{statuses:?}");
        assert!(statuses.is_empty(), "{statuses:?}");
        for (i, (a, g)) in rec
            .acc()
            .unwrap()
            .iter()
            .zip(rec.gyr().unwrap())
            .enumerate()
        {
            assert!(
                (a - Vector3::new(1.0, -2.0, 9.80665)).norm() < 0.01,
                "sample {i}: acc {a}"
            );
            assert!((g.y - 0.01 * i as f64).abs() < 0.002, "sample {i}: gyr {g}");
        }
        assert!((rec.t_s[59] - 0.3).abs() < 1e-9, "t {}", rec.t_s[59]);

        // No config frame at all: held to the end, then read with the default ranges, and said so.
        let mut enc = Encoder::new();
        let untold: Vec<u8> = (0..20).flat_map(|i| data(&mut enc, &mut buf, i)).collect();
        let mut link = Link::new();
        link.start_recording();
        let (mut n, mut statuses) = (0, Vec::new());
        let mut on = |e| match e {
            SourceEvent::Samples(s) => n += s.len(),
            SourceEvent::Status(m) => statuses.push(m),
            _ => {}
        };
        link.feed(&untold, &mut on);
        link.finish(&mut on);
        assert_eq!(n, 20);
        assert!(
            statuses.len() == 1 && statuses[0].contains("without a config frame: its 20 samples"),
            "{statuses:?}"
        );
        // Counts of +-16 g read at +-2 g's 16384 LSB/g: an eighth of g.
        let a = link.recording().acc().unwrap()[0];
        assert!((a.z - 9.80665 / 8.0).abs() < 0.01, "{a}");
    }

    #[test]
    fn a_restart_frame_counts_the_nominal_period_not_its_word() {
        // The firmware's first frame after a (re)start carries FLAG_DT_NOMINAL: whatever its dt word
        // says (here 40 ms, the time since its loop began), the page integrates 1 / 333 Hz.
        let cfg = Config::default();
        let mut enc = Encoder::new();
        let mut bytes = Vec::new();
        let mut buf = [0u8; imu_wire::MAX_FRAME];
        let k = enc.config(&cfg, &mut buf).unwrap();
        bytes.extend_from_slice(&buf[..k]);
        for (dt_us, flags) in [
            (40_000, imu_wire::sample::FLAG_DT_NOMINAL),
            (3000, 0),
            (3000, 0),
        ] {
            let raw = imu_wire::RawSample {
                dt_us,
                flags,
                ..Default::default()
            };
            let k = enc.data(&raw, &mut buf).unwrap();
            bytes.extend_from_slice(&buf[..k]);
        }
        let mut link = Link::new();
        let mut t = Vec::new();
        link.feed(&bytes, &mut |e| {
            if let SourceEvent::Samples(s) = e {
                t.extend(s.iter().map(|s| s.t_s));
            }
        });
        assert_eq!(t.len(), 3);
        assert!((t[0] - 1.0 / 333.0).abs() < 1e-12, "{t:?}");
        assert!((t[2] - (1.0 / 333.0 + 0.006)).abs() < 1e-12, "{t:?}");
    }

    #[test]
    fn corruption_is_counted_not_fatal() {
        let mut bytes = frames(50, 0.005);
        // Flip a payload byte in frame 10 and insert garbage before frame 20.
        let f = imu_wire::FrameType::Data.frame_len();
        let cfg_len = imu_wire::FrameType::Config.frame_len();
        bytes[cfg_len + 10 * f + 8] ^= 0x40;
        let at = cfg_len + 20 * f;
        bytes.splice(at..at, [0x13, 0xA5, 0x00, 0x77]);
        let mut link = Link::new();
        let mut n = 0;
        link.feed(&bytes, &mut |e| {
            if let SourceEvent::Samples(s) = e {
                n += s.len()
            }
        });
        let st = link.stats();
        assert_eq!(n, 49);
        assert_eq!(st.crc_errors, 1);
        assert!(st.resyncs >= 1 && st.gaps == 1, "{st:?}");
    }
}
