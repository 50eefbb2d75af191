//! Sample times from the frames' dt: what the app and the CLI use to build a recording.
//!
//! The time of a data frame is the sum of the dt of the frames so far. Frames lost on the way
//! (counted by the sequence numbers of frames of any type) are taken as data frames at the last
//! interval, so the timeline does not shrink after a dropout. A zero interval after the first
//! frame becomes 1 us so times strictly increase. The first update of a board's stream
//! (`FLAG_DT_NOMINAL`: no measured interval) takes the nominal period of the rate in force (the
//! decoder's `si.dt_s`), whatever its dt word holds. Text lines have no dt: they get `n / rate`.

use crate::decoder::Event;

/// Turns decoder events into sample times, s.
#[derive(Debug, Clone)]
pub struct Timeline {
    t_us: u64,
    last_dt_us: u64,
    last_seq: Option<u16>,
    lost: u64,
    samples: u64,
    text_samples: u64,
    text_rate_hz: f64,
}

impl Timeline {
    /// A timeline; text samples are spaced by 1 / `text_rate_hz` s (give the source's rate).
    pub fn new(text_rate_hz: f64) -> Self {
        Self {
            t_us: 0,
            last_dt_us: 0,
            last_seq: None,
            lost: 0,
            samples: 0,
            text_samples: 0,
            text_rate_hz,
        }
    }

    /// Frames estimated lost so far (gaps of the sequence counter).
    pub fn frames_lost(&self) -> u64 {
        self.lost
    }

    /// The time of this event's sample, s: `Some` for `Data` and `Text` events, `None` for the
    /// others (which still advance the sequence bookkeeping).
    pub fn time_of(&mut self, e: &Event) -> Option<f64> {
        let seq = match *e {
            Event::Data { seq, .. }
            | Event::Config { seq, .. }
            | Event::Status { seq, .. }
            | Event::Baro { seq, .. } => seq,
            Event::Text(_) => {
                let t = self.text_samples as f64 / self.text_rate_hz;
                self.text_samples += 1;
                return Some(t);
            }
        };
        let mut gap = 0u64;
        if let Some(last) = self.last_seq {
            let d = seq.wrapping_sub(last);
            if d > 1 && d <= 0x8000 {
                gap = d as u64 - 1;
            }
        }
        self.last_seq = Some(seq);
        self.lost += gap;
        self.t_us += gap * self.last_dt_us;
        let Event::Data { raw, si, .. } = e else {
            return None;
        };
        let dt = match si.dt_s {
            // Rounded to the nearest us (no_std: no f64::round; the period is positive).
            Some(nominal_s) if raw.dt_nominal() => (nominal_s * 1e6 + 0.5) as u64,
            _ => raw.dt_us as u64,
        };
        self.t_us += if self.samples == 0 { dt } else { dt.max(1) };
        if dt > 0 {
            self.last_dt_us = dt;
        }
        self.samples += 1;
        Some(self.t_us as f64 / 1e6)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::sample::RawSample;
    use crate::si::SiSample;

    fn data(seq: u16, dt_us: u16) -> Event {
        Event::Data {
            seq,
            raw: RawSample {
                dt_us,
                ..RawSample::default()
            },
            si: SiSample::default(),
        }
    }

    #[test]
    fn sums_dt_and_fills_gaps() {
        let mut t = Timeline::new(100.0);
        assert_eq!(t.time_of(&data(10, 0)), Some(0.0));
        assert_eq!(
            t.time_of(&Event::Config {
                seq: 11,
                config: Config::default()
            }),
            None
        );
        assert_eq!(t.time_of(&data(12, 3000)), Some(0.003));
        // Frames 13 and 14 lost: two intervals of 3 ms before this one of 2.5 ms.
        assert_eq!(t.time_of(&data(15, 2500)), Some(0.0115));
        assert_eq!(t.frames_lost(), 2);
        assert_eq!(
            t.time_of(&data(16, 0)),
            Some(0.011501),
            "times strictly increase"
        );
        // A restart: the first frame's word says 40 ms (time since the loop began), its flag says
        // the interval is unknown; the decoder's nominal 1 / 333 Hz is taken (3003 us).
        let restart = Event::Data {
            seq: 17,
            raw: RawSample {
                dt_us: 40_000,
                flags: crate::sample::FLAG_DT_NOMINAL,
                ..RawSample::default()
            },
            si: Config::default().to_si(&RawSample {
                dt_us: 40_000,
                flags: crate::sample::FLAG_DT_NOMINAL,
                ..RawSample::default()
            }),
        };
        assert_eq!(t.time_of(&restart), Some(0.014504));
        let mut x = Timeline::new(50.0);
        assert_eq!(x.time_of(&Event::Text(SiSample::default())), Some(0.0));
        assert_eq!(x.time_of(&Event::Text(SiSample::default())), Some(0.02));
    }
}
