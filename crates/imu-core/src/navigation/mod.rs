//! Navigation: everything that turns samples into a track (thesis 5.2-5.5, ch. 7 and beyond). The strapdown
//! integration and the thesis pipeline (gravity tracking, double integration), the stance detectors, the
//! zero-velocity-aided error-state filter, level-floor resets, track metrics, the drift budget and `track()`.

pub mod adaptive_threshold;
pub mod drift_budget;
pub mod drift_elimination;
pub mod error_state;
pub mod ground_truth;
pub mod gyro_saturation;
pub mod level_floor;
pub mod mag_heading;
pub mod magnetic_north;
pub mod motion_mode;
pub mod position;
pub mod pyshoe_score;
pub mod rts_smoother;
pub mod stance_detector;
pub mod strapdown;
pub mod thesis_pipeline;
pub mod track_metrics;
pub mod zupt_eskf;
