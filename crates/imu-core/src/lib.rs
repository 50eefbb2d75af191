//! imu-lab numeric core: the sensor models of Leporcq (2018) ch. 4, the simulation of ch. 6,
//! the calibrations of 5.1, rotation and integration of ch. 3 and 5.2-5.5, and position.
//!
//! Knows nothing of the browser. One concept per file; names and equation numbers follow the thesis.
//!
//! Module declarations are added one line each, in the section of the engineer that owns the file.

pub mod calibration;
pub mod ekf;
pub mod lm;
pub mod progress;
pub mod recording;

// accel-gyro (H3)
pub mod accel_calibration;
pub mod calibrate_all;
pub mod gyro_calibration;
pub mod gyro_ekf;
pub mod pso;
pub mod static_detector;

// sim-mag (H2)
pub mod ellipsoid_fit;
pub mod mag_calibration;
pub mod mag_ekf;
pub mod mag_quality;
pub mod rotation;
pub mod simulation;

// formats (H1)
pub mod allan;
pub mod calibration_file;
pub mod gram_schmidt;
pub mod import;
pub mod quadrature;
pub mod recording_csv;

// position (H5)
pub mod drift_budget;
pub mod level_floor;
pub mod position;
pub mod stance_detector;
pub mod strapdown;
pub mod thesis_pipeline;
pub mod track_metrics;
pub mod zupt_eskf;

pub use calibration::{
    CalibrationError, CalibrationMeta, CalibrationSet, Method, SensorCalibration, SensorKind,
    SensorModel,
};
pub use progress::{Progress, Silent};
pub use recording::{Recording, RecordingError, Sample};
