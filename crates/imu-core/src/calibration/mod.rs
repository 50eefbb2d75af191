//! Sensor calibration (thesis 5.1, ch. 6.3): the sensor error model and calibration set (`sensor_model`),
//! the calibration file format, quality metrics, sphere coverage (one definition, live and solved),
//! still-pose detection, and one file per method: the magnetometer EKF and ellipsoid fit, the gyrometer
//! EKF and fits, the accelerometer PSO and fits, calibrate-all.

pub mod accel_calibration;
pub mod calibrate_all;
pub mod calibration_file;
pub mod ellipsoid_fit;
pub mod frame_consistency;
pub mod gyro_calibration;
pub mod gyro_ekf;
pub mod live_mag_coverage;
pub mod mag_calibration;
pub mod mag_ekf;
pub mod mag_quality;
pub mod measured_unit;
pub mod pose_plan;
pub mod result_check;
pub mod sensor_delay;
pub mod sensor_model;
pub mod sphere_coverage;
pub mod static_detector;

pub use sensor_model::*;
