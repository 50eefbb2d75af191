//! Recordings in and out: the in-memory [`recording::Recording`] (SI units), its CSV form, and importers
//! of other tools' formats (imucal, x-io, PyShoe, imu_tk, MotionCal).

pub mod gyro_stamp;
pub mod import;
pub mod provenance;
pub mod recording;
pub mod recording_csv;
pub mod truth;
