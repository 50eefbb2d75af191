//! imu-lab numeric core: the sensor models of Leporcq (2018) ch. 4, the simulation of ch. 6,
//! the calibrations of 5.1, rotation and integration of ch. 3 and 5.2-5.5, and position.
//!
//! Knows nothing of the browser. One concept per file; names and equation numbers follow the thesis.
//! The folders follow the thesis:
//! - [`math`]: rotation, Gram-Schmidt, quadratures, EKF, Levenberg-Marquardt, particle swarm (ch. 3, 5.3, 5.5, 5.6);
//! - [`calibration`]: sensor models and the calibration methods (5.1, 6.3);
//! - [`noise`]: noise characterisation (Allan deviation);
//! - [`navigation`]: everything that turns samples into a track (5.2-5.5, ch. 7 and beyond);
//! - [`io`]: recordings, their CSV form and other tools' formats;
//! - [`simulation`]: synthetic recordings with known truth (ch. 6).

pub mod calibration;
pub mod io;
pub mod math;
pub mod navigation;
pub mod noise;
pub mod progress;
pub mod simulation;

pub use calibration::{
    CalibrationError, CalibrationMeta, CalibrationSet, Method, SensorCalibration, SensorKind,
    SensorModel,
};
pub use io::recording::{Recording, RecordingError, Sample};
pub use progress::{Progress, Silent};
