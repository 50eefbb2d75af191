//! Calibration and tracking jobs in a dedicated Web Worker, so the page stays responsive.
//!
//! # API (used by the Calibrate and Position screens)
//! - [`protocol`]: [`Request`] `{ id, job: Job }`, [`Job`] (`Ping`, `CalibrateMag`, `CalibrateGyro`, `CalibrateAccel`, `CalibrateAll`, `Track`), [`Response`]
//!   (`Ready`, `Progress { id, fraction, stage }`, `Done { id, result: JobResult }` (`Pong`, `Mag`, `Gyro`, `Accel`, `All`, `Track`), `Failed { id, message }`),
//!   all JSON text over `postMessage`. Recordings travel as [`RecordingData`] (`RecordingData::from(&rec)`);
//!   from [`packed::PACK_MIN_SAMPLES`] samples on, the page sends the recording as a transferred `Float64Array`
//!   beside the JSON (`{ json, columns }`, [`packed`]) instead of inside it.
//! - [`WorkerClient`] (wasm): `WorkerClient::spawn()?` (loads [`client::WORKER_URL`] = `./worker_loader.js`,
//!   which Trunk emits next to `index.html`), then
//!   `client.run(job, |fraction, stage| ..).await -> Result<JobResult, WorkerError>`; `client.cancel()` terminates
//!   the worker (every pending job resolves `Err(WorkerError::Cancelled)`) and spawns a new one. Requests sent
//!   before the worker is loaded are queued until it posts `Ready`.
//! - [`run_job`]: the same computation without a worker (tests, CLI-like use).
//! - The worker binary is `src/bin/worker.rs` -> [`host::serve`] -> [`server::handle_request`].
//!
//! Cancel = terminate + respawn, because a job is one busy wasm call that cannot receive a message until it
//! returns. Progress is thinned to about one message per 1% (or a new kind of stage).

#[cfg(target_arch = "wasm32")]
pub mod client;
pub mod dispatch;
#[cfg(target_arch = "wasm32")]
pub mod host;
pub mod packed;
pub mod protocol;
pub mod recording_data;
pub mod server;

#[cfg(target_arch = "wasm32")]
pub use client::{WorkerClient, WorkerError, WORKER_URL};
pub use dispatch::run_job;
pub use protocol::{Job, JobResult, MagQualityData, Request, Response};
pub use recording_data::RecordingData;
