//! The five screens (Live, Calibrate, Library, Position, Thesis ch. 6) and the glue between the app and its sample
//! sources. `dead_reckoning`, `calibrate_jobs`, `calibrate_state` and `position_jobs` are plain numerics, job
//! building and state (tested natively); the rest needs a browser.

#[cfg(target_arch = "wasm32")]
pub mod about;
pub mod dead_reckoning;
pub mod frame_note;

#[cfg(target_arch = "wasm32")]
pub mod calibrate;
pub mod calibrate_jobs;
pub mod calibrate_state;
#[cfg(target_arch = "wasm32")]
pub mod library;
#[cfg(target_arch = "wasm32")]
pub mod live;
#[cfg(target_arch = "wasm32")]
pub mod position;
pub mod position_jobs;
#[cfg(target_arch = "wasm32")]
pub mod position_state;
pub mod quality_labels;
#[cfg(target_arch = "wasm32")]
pub mod record_guard;
#[cfg(target_arch = "wasm32")]
pub mod shared_worker;
#[cfg(target_arch = "wasm32")]
pub mod source_glue;
#[cfg(target_arch = "wasm32")]
pub mod thesis;
#[cfg(target_arch = "wasm32")]
pub mod thesis_state;
