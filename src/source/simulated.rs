//! The simulated board (the page's default source): `imu_core::simulation` produces a recording, which is
//! quantised and framed by the same `imu_wire::Encoder` the firmware uses, so it reaches the app through the
//! same decoder as a real board. It loops forever (the sequence counter keeps counting across loops).

use super::SourceError;
use imu_core::simulation::{simulate, Distortions, Noise, Scenario, SimConfig};
use imu_core::Recording;
use imu_wire::board::BoardSettings;
use imu_wire::{Config, Encoder, SiSample, MAX_FRAME};

/// The motion the simulated board makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Motion {
    /// Tumbling over the whole sphere (magnetometer calibration).
    #[default]
    Tumble,
    /// Still poses joined by rotations (accelerometer calibration).
    StaticPoses,
    /// Turns about each axis (gyrometer calibration).
    Rotations,
    /// Out and back along a straight line on a table, stopping at the ends (thesis 6.6.4).
    StopAndGo,
}

impl Motion {
    pub const ALL: [Motion; 4] = [
        Motion::Tumble,
        Motion::StaticPoses,
        Motion::Rotations,
        Motion::StopAndGo,
    ];

    /// Stable name (select values, URL parameter `motion=`).
    pub fn as_str(self) -> &'static str {
        match self {
            Motion::Tumble => "tumble",
            Motion::StaticPoses => "static-poses",
            Motion::Rotations => "rotations",
            Motion::StopAndGo => "stop-and-go",
        }
    }

    /// The motion named by `as_str`.
    pub fn parse(s: &str) -> Option<Motion> {
        Motion::ALL.into_iter().find(|m| m.as_str() == s)
    }

    pub fn label(self) -> &'static str {
        match self {
            Motion::Tumble => "tumble (magnetometer)",
            Motion::StaticPoses => "static poses (accelerometer)",
            Motion::Rotations => "rotations (gyrometer)",
            Motion::StopAndGo => "stop-and-go straight line (position)",
        }
    }
}

/// The sensor errors the simulated board has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Distortion {
    /// A perfect sensor.
    None,
    /// The thesis's distortions of 6.3.1-6.3.3 (K, bias_m; S_g, bias_g; T, bias_a).
    #[default]
    Thesis,
}

impl Distortion {
    /// Stable name (select values).
    pub fn as_str(self) -> &'static str {
        match self {
            Distortion::Thesis => "thesis",
            Distortion::None => "none",
        }
    }
}

/// What to simulate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    pub motion: Motion,
    pub distortion: Distortion,
    /// Datasheet noise (MPU-9250 Table 1, AK8963) when true, none when false.
    pub noise: bool,
    /// Hz (the firmware's default is 333 Hz; the thesis's board ran at about 200 Hz).
    pub rate_hz: f64,
    /// Length of one loop, s (static poses and stop-and-go have their own length).
    pub duration_s: f64,
    pub seed: u64,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            motion: Motion::Tumble,
            distortion: Distortion::Thesis,
            noise: true,
            rate_hz: 200.0,
            duration_s: 60.0,
            seed: 1,
        }
    }
}

/// A board that streams a simulated recording as wire frames.
pub struct SimulatedBoard {
    recording: Recording,
    config: Config,
    encoder: Encoder,
    /// Next sample index within the loop.
    next: usize,
    /// Board time at the start of the current loop, s.
    loop_start_s: f64,
    /// Board time of the last emitted sample, s.
    last_t_s: f64,
    config_sent: bool,
}

impl SimulatedBoard {
    pub fn new(s: &SimSettings) -> Result<Self, SourceError> {
        let scenario = match s.motion {
            Motion::Tumble => Scenario::Tumble,
            Motion::StaticPoses => Scenario::StaticPoses { n: 12 },
            Motion::Rotations => Scenario::Rotations,
            Motion::StopAndGo => Scenario::StopAndGo {
                distance_m: 1.0,
                legs: 4,
            },
        };
        if !(s.rate_hz.is_finite() && (10.0..=2000.0).contains(&s.rate_hz)) {
            return Err(SourceError::Simulation(format!(
                "a rate of {} Hz is outside 10..2000 Hz",
                s.rate_hz
            )));
        }
        let cfg = SimConfig {
            scenario,
            seed: s.seed,
            rate_hz: s.rate_hz,
            duration_s: s.duration_s.clamp(1.0, 600.0),
            noise: if s.noise {
                Noise::Datasheet
            } else {
                Noise::None
            },
            distortions: match s.distortion {
                Distortion::None => Distortions::none(),
                Distortion::Thesis => Distortions::thesis(),
            },
            ..SimConfig::default()
        };
        let sim = simulate(&cfg).map_err(|e| SourceError::Simulation(e.to_string()))?;
        if sim.recording.len() < 2 {
            return Err(SourceError::Simulation(
                "the simulation produced fewer than 2 samples".into(),
            ));
        }
        // The firmware's ranges (the widest, +-16 g and +-2000 deg/s; the chip's power-on 2 g / 250 deg/s
        // would clip a tumble), the full scale the simulated board declares
        // (`imu_core::io::provenance::source_gyro_full_scale_rad_s`).
        let config = Config {
            accel_range: BoardSettings::ACCEL_RANGE,
            gyro_range: BoardSettings::GYRO_RANGE,
            sample_rate_hz: s.rate_hz.round() as u16,
            ..Config::default()
        };
        Ok(SimulatedBoard {
            recording: sim.recording,
            config,
            encoder: Encoder::new(),
            next: 0,
            loop_start_s: 0.0,
            last_t_s: 0.0,
            config_sent: false,
        })
    }

    /// The board configuration it announces.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Length of one loop, s.
    pub fn loop_duration_s(&self) -> f64 {
        let t = &self.recording.t_s;
        t[t.len() - 1] - t[0] + (t[1] - t[0])
    }

    /// The wire bytes of every sample up to `board_time_s` since the start (a config frame first).
    pub fn bytes_until(&mut self, board_time_s: f64) -> Vec<u8> {
        let mut out = Vec::new();
        let mut buf = [0u8; MAX_FRAME];
        if !self.config_sent {
            if let Ok(k) = self.encoder.config(&self.config, &mut buf) {
                out.extend_from_slice(&buf[..k]);
            }
            self.config_sent = true;
        }
        let t0 = self.recording.t_s[0];
        let period = self.loop_duration_s();
        // Bound one call (a background tab resumes with a large time jump): at most 10 s of samples.
        let mut budget = (10.0 * f64::from(self.config.sample_rate_hz)) as usize;
        loop {
            if self.next == self.recording.len() {
                self.next = 0;
                self.loop_start_s += period;
            }
            let t = self.loop_start_s + self.recording.t_s[self.next] - t0;
            if t > board_time_s || budget == 0 {
                break;
            }
            let Some(s) = self.recording.sample(self.next) else {
                break;
            };
            let dt = if self.next == 0 && self.loop_start_s == 0.0 {
                self.recording.t_s[1] - t0
            } else {
                t - self.last_t_s
            };
            let si = SiSample {
                dt_s: Some(dt),
                acc: s.acc.map_or([0.0; 3], |v| [v.x, v.y, v.z]),
                gyr: s.gyr.map_or([0.0; 3], |v| [v.x, v.y, v.z]),
                mag: s.mag.map(|v| [v.x, v.y, v.z]),
                mag_fresh: true,
                mag_overflow: false,
                temp_c: Some(s.temp_c.unwrap_or(25.0)),
            };
            if let Ok(k) = self.encoder.data_si(&self.config, &si, &mut buf) {
                out.extend_from_slice(&buf[..k]);
            }
            self.last_t_s = t;
            self.next += 1;
            budget -= 1;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::{Link, SourceEvent};

    #[test]
    fn streams_through_the_link_and_loops() {
        let mut board = SimulatedBoard::new(&SimSettings {
            motion: Motion::Tumble,
            duration_s: 2.0,
            noise: false,
            ..SimSettings::default()
        })
        .unwrap();
        let mut link = Link::new();
        link.start_recording();
        let mut configs = Vec::new();
        // 5 s in 20 ms ticks, as the page's timer does: 2.5 loops of 2 s.
        for tick in 1..=250 {
            let bytes = board.bytes_until(tick as f64 * 0.02);
            link.feed(&bytes, &mut |e| {
                if let SourceEvent::Config(c) = e {
                    configs.push(c)
                }
            });
        }
        let rec = link.stop_recording();
        assert_eq!(configs.len(), 1);
        assert_eq!(configs[0].sample_rate_hz, 200);
        assert!(
            (rec.len() as i64 - 1000).abs() <= 1,
            "{} samples in 5 s at 200 Hz",
            rec.len()
        );
        let st = link.stats();
        assert_eq!((st.crc_errors, st.gaps, st.resyncs), (0, 0, 0));
        assert!((st.rate_hz - 200.0).abs() < 0.5, "{}", st.rate_hz);
        // Time increases steadily across the loop boundary.
        assert!(rec
            .t_s
            .windows(2)
            .all(|w| (w[1] - w[0] - 0.005).abs() < 1e-5));
        // The thesis's magnetometer distortion is in the data: |m| is not the 52 uT field.
        let spread = rec
            .mag()
            .unwrap()
            .iter()
            .map(|m| m.norm())
            .fold((f64::MAX, 0.0f64), |a, n| (a.0.min(n), a.1.max(n)));
        assert!(spread.1 - spread.0 > 10.0, "{spread:?}");
    }

    #[test]
    fn every_motion_simulates() {
        for motion in Motion::ALL {
            let mut b = SimulatedBoard::new(&SimSettings {
                motion,
                duration_s: 2.0,
                ..SimSettings::default()
            })
            .unwrap_or_else(|e| panic!("{motion:?}: {e}"));
            assert!(b.bytes_until(0.5).len() > 90 * 31, "{motion:?}");
        }
        assert!(SimulatedBoard::new(&SimSettings {
            rate_hz: 0.0,
            ..SimSettings::default()
        })
        .is_err());
    }
}
