//! What a gyro sample stands for: the rate at its time stamp, or the mean rate over the interval that ends there.
//! A property of the sensor that delivered the recording, so its source declares it
//! (`io::import::Format::gyro_stamp`, `simulation::Scenario::gyro_stamp`), and two readers use it: the
//! lag estimate (`calibration::sensor_delay`: an interval mean stands half a sample before its stamp) and the
//! attitude step of the position filter (`navigation::zupt_eskf`: an interval mean is the step's rate as it
//! is, point samples give the trapezoid between them).
//!
//! Physically a MEMS gyroscope read from its output register at each output tick delivers a point sample of
//! its low-passed rate (the low-pass filter's group delay is a lag, `sensor_delay`); an IMU that oversamples
//! and averages (boxcar) the internal samples since the previous output, or integrates them to a delta angle,
//! delivers the interval mean; the thesis's simulation (Eq. 6.1: gyr(k) = Omega(k) / dt) is an interval mean.

/// The instant a gyro sample stands for (the other stream's sample always stands at its time stamp).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GyroStamp {
    /// Sample k is the rate at t_k (a real sensor's reading; a trajectory sampled at t_k).
    #[default]
    Instant,
    /// Sample k is the mean rate over (t_k-1, t_k], standing at t_k - dt/2 (the thesis's Eq. 6.1 simulation).
    IntervalMean,
}

impl GyroStamp {
    /// How many samples before its time stamp a gyro sample stands.
    pub(crate) fn offset_samples(self) -> f64 {
        match self {
            GyroStamp::Instant => 0.0,
            GyroStamp::IntervalMean => 0.5,
        }
    }
}
