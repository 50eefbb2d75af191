//! The link: runs `imu_wire::Decoder` over byte chunks from any source and turns its events into
//! [`SourceEvent`]s (SI samples with a running time, config, the board's status frames, link statistics), and keeps the
//! recording while recording is on. A disconnect does not clear it.

use super::{LinkStats, SourceEvent};
use imu_core::{Recording, Sample};
use imu_wire::{Config, Decoder, Event, SiSample};
use nalgebra::Vector3;

/// Samples used for the rate estimate (board time).
const RATE_WINDOW: usize = 256;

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
        self.handle(events, emit);
    }

    fn handle(&mut self, events: Vec<Event>, emit: &mut dyn FnMut(SourceEvent)) {
        let mut samples = Vec::new();
        for e in events {
            match e {
                Event::Data { si, .. } | Event::Text(si) => {
                    if let Some(s) = self.sample(&si) {
                        samples.push(s);
                    }
                }
                Event::Config { config, .. } => emit(SourceEvent::Config(config)),
                Event::Status { status, .. } => emit(SourceEvent::Board(status)),
                Event::Baro { .. } => {}
            }
        }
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
