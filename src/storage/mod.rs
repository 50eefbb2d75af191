//! Calibration library kept in the browser (localStorage), calibration files, share links.
//!
//! # API (used by the Library and Calibrate screens)
//! - [`KeyValueStore`]: `get/set/remove` with typed [`StorageError`] (`QuotaExceeded`, `Unavailable`, `Other`).
//!   Implementations: [`LocalStorage::open()`] (wasm only) and [`MemoryStore`] (tests; `with_quota(bytes)`).
//! - [`Library<S>`]: `Library::new(store)`, then
//!   `entries()`, `entry(id)`, `calibration(id) -> CalibrationSet`, `save(&CalibrationSet) -> id`,
//!   `set_active(Some(id) | None)`, `active() -> Option<(LibraryEntry, CalibrationSet)>`, `rename(id, name)`,
//!   `delete(id) -> Deleted`, `restore(&Deleted)` (undo), `reset()` (after `Corrupt`), `export(id) -> ExportFile { file_name, mime, text }`,
//!   `import_file(&[u8]) -> id`, `share_link(id, page_url) -> String`,
//!   `import_share_fragment(location.hash) -> Option<id>`.
//!   All return [`LibraryError`], whose `Display` is the sentence to show. Any failed call leaves the library
//!   unchanged (one atomic write per change); saving an identical calibration twice returns the first id;
//!   `save` dates each sensor calibration that has no date.
//! - [`parse_calibration_file`]: validate a picked file without touching the library (size <= [`MAX_FILE_BYTES`],
//!   UTF-8, `imu_core::calibration::calibration_file::from_json`).
//! - [`share::link`] / [`share::calibration_from_fragment`]: the `#cal=<base64url>` fragment on its own.
//!
//! The stored form is one JSON document under [`LIBRARY_KEY`]: `{ version: 1, entries: [LibraryEntry], active }`.

pub mod kv;
pub mod library;
#[cfg(target_arch = "wasm32")]
pub mod local;
pub mod share;

pub use kv::{KeyValueStore, MemoryStore, StorageError};
pub use library::{
    iso_from_unix, now_iso, parse_calibration_file, Deleted, ExportFile, Library, LibraryEntry,
    LibraryError, StoredLibrary, LIBRARY_KEY, MAX_FILE_BYTES,
};
#[cfg(target_arch = "wasm32")]
pub use local::{js_error_text, storage_error, LocalStorage};
