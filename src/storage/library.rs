//! The calibration library: saved calibrations (name, date, board, method, quality) kept in one key of a
//! [`KeyValueStore`], with an active selection, rename, delete, export/import of calibration files
//! (`docs/calibration-format.md`, `imu_core::calibration::calibration_file`) and share links.
//!
//! Every change is written as one `set` of the whole library, so a refused write (a full store) leaves the
//! library exactly as it was, and a bad import changes nothing. Damaged stored data is reported as
//! [`LibraryError::Corrupt`], never a panic.

use super::kv::{KeyValueStore, StorageError};
use super::share;
use imu_core::calibration::calibration_file;
use imu_core::calibration::CalibrationSet;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use thiserror::Error;

/// The store key holding the whole library (JSON of [`StoredLibrary`]).
pub const LIBRARY_KEY: &str = "imu-lab/library/v1";
/// The largest calibration file accepted, bytes: the core's limit (`calibration_file::MAX_BYTES`, 1 MB), the
/// one `docs/calibration-format.md` states, so the app, the CLI and the docs agree. A real file is a few kB.
pub const MAX_FILE_BYTES: usize = calibration_file::MAX_BYTES;

/// One saved calibration, as listed in the Library screen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LibraryEntry {
    /// Stable id within this browser ("cal-1", "cal-2", ...).
    pub id: String,
    /// Display name (also the `name` inside the calibration file).
    pub name: String,
    /// When the calibration was made (its newest sensor's date; the save time for an undated one), ISO 8601 UTC.
    pub date: String,
    /// Board name from the calibration file.
    pub board: String,
    /// "thesis", "improved" or "mixed" (sensors calibrated by different methods), from each sensor's meta.method.
    pub method: String,
    /// Which sensors it calibrates, e.g. ["magnetometer", "gyrometer"].
    pub sensors: Vec<String>,
    /// Quality numbers of every sensor, keyed "<sensor>.<metric>" (e.g. "magnetometer.spread_pct"); finite only.
    pub quality: BTreeMap<String, f64>,
    /// The calibration file text (JSON, `imu_core::calibration::calibration_file` format).
    pub calibration: String,
}

/// What is kept under [`LIBRARY_KEY`].
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StoredLibrary {
    pub version: u32,
    pub entries: Vec<LibraryEntry>,
    /// Id of the active calibration (applied to the live stream), if any.
    pub active: Option<String>,
    /// Number for the next id; ids are never reused, so a stale reference to a deleted entry cannot hit a new one.
    #[serde(default)]
    pub next_id: u64,
}

/// An entry just deleted, kept by the page so the user can undo.
#[derive(Debug, Clone, PartialEq)]
pub struct Deleted {
    pub entry: LibraryEntry,
    /// Its place in the list.
    pub index: usize,
    /// Whether it was the active calibration.
    pub was_active: bool,
}

/// A file to hand to the user (see `source::file::download_text`).
#[derive(Debug, Clone, PartialEq)]
pub struct ExportFile {
    pub file_name: String,
    pub mime: &'static str,
    pub text: String,
}

/// Why a library operation failed; nothing in the library changed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LibraryError {
    #[error(transparent)]
    Storage(#[from] StorageError),
    #[error(
        "the calibration library saved in this browser is damaged ({0}); export what you need from another copy and \
         press \"Reset library\" to start an empty one"
    )]
    Corrupt(String),
    #[error(
        "no calibration with id '{0}' in the library (deleted in another tab?): reload the list"
    )]
    NotFound(String),
    #[error(
        "the file is {bytes} bytes, far larger than a calibration file (at most {max} bytes): choose the .json \
         file imu-lab exported; nothing was added"
    )]
    TooLarge { bytes: usize, max: usize },
    #[error("the file is not text (not valid UTF-8): choose the .json file imu-lab exported; nothing was added")]
    NotText,
    #[error("the file is not a valid calibration file: {0}; nothing was added")]
    Invalid(String),
    #[error("the share link does not carry a readable calibration ({0}): ask for a new link or for the .json file")]
    BadShareLink(String),
    #[error("a calibration needs a name: type at least one visible character")]
    EmptyName,
}

impl From<share::BadLink> for LibraryError {
    fn from(e: share::BadLink) -> Self {
        LibraryError::BadShareLink(e.0)
    }
}

/// The calibration library over any store (`LocalStorage` on the page, `MemoryStore` in tests).
pub struct Library<S: KeyValueStore> {
    store: S,
    clock: fn() -> String,
}

impl<S: KeyValueStore> Library<S> {
    /// A library kept in `store`, dated by the system clock.
    pub fn new(store: S) -> Self {
        Library {
            store,
            clock: now_iso,
        }
    }

    /// A library whose entries are dated by `clock` (tests use a fixed date).
    pub fn with_clock(store: S, clock: fn() -> String) -> Self {
        Library { store, clock }
    }

    /// The underlying store.
    pub fn store(&self) -> &S {
        &self.store
    }

    /// The underlying store, mutable (tests shrink a `MemoryStore` quota through this).
    pub fn store_mut(&mut self) -> &mut S {
        &mut self.store
    }

    /// Reads the whole library; a missing key is an empty library, damaged JSON is `Corrupt`.
    pub fn load(&self) -> Result<StoredLibrary, LibraryError> {
        let Some(text) = self.store.get(LIBRARY_KEY)? else {
            return Ok(StoredLibrary {
                version: 1,
                ..Default::default()
            });
        };
        let lib: StoredLibrary =
            serde_json::from_str(&text).map_err(|e| LibraryError::Corrupt(e.to_string()))?;
        if lib.version != 1 {
            return Err(LibraryError::Corrupt(format!(
                "it was written by another imu-lab version (library version {}, this page reads 1)",
                lib.version
            )));
        }
        Ok(lib)
    }

    fn write(&mut self, lib: &StoredLibrary) -> Result<(), LibraryError> {
        let text = serde_json::to_string(lib).map_err(|e| LibraryError::Corrupt(e.to_string()))?;
        self.store.set(LIBRARY_KEY, &text)?;
        Ok(())
    }

    /// The saved calibrations, oldest first.
    pub fn entries(&self) -> Result<Vec<LibraryEntry>, LibraryError> {
        Ok(self.load()?.entries)
    }

    /// One entry by id.
    pub fn entry(&self, id: &str) -> Result<LibraryEntry, LibraryError> {
        self.load()?
            .entries
            .into_iter()
            .find(|e| e.id == id)
            .ok_or_else(|| LibraryError::NotFound(id.to_string()))
    }

    /// The calibration of an entry, parsed and validated.
    pub fn calibration(&self, id: &str) -> Result<CalibrationSet, LibraryError> {
        let e = self.entry(id)?;
        calibration_file::from_json(&e.calibration)
            .map_err(|err| LibraryError::Corrupt(format!("entry '{id}': {err}")))
    }

    /// Saves a calibration as a new entry and returns its id. An identical calibration already saved is not
    /// duplicated: its id is returned.
    /// A sensor calibration without a date is dated now (the file then says when it was made).
    pub fn save(&mut self, set: &CalibrationSet) -> Result<String, LibraryError> {
        let undated = calibration_file::to_json(&without_dates(set));
        let mut lib = self.load()?;
        if let Some(existing) = lib.entries.iter().find(|e| {
            calibration_file::from_json(&e.calibration)
                .map(|c| calibration_file::to_json(&without_dates(&c)) == undated)
                .unwrap_or(false)
        }) {
            return Ok(existing.id.clone());
        }
        let now = (self.clock)();
        let mut dated = set.clone();
        for cal in [
            &mut dated.magnetometer,
            &mut dated.gyrometer,
            &mut dated.accelerometer,
        ]
        .into_iter()
        .flatten()
        {
            if cal.meta.date.trim().is_empty() {
                cal.meta.date = now.clone();
            }
        }
        let json = calibration_file::to_json(&dated);
        // Validate what we are about to keep, so the library never holds a file it cannot read back.
        let checked =
            calibration_file::from_json(&json).map_err(|e| LibraryError::Invalid(e.to_string()))?;
        let id = next_id(&mut lib);
        // The entry is dated by the calibration itself (its newest sensor), not by this import: a re-import or
        // a share link keeps the date it was made.
        let date = [
            &checked.magnetometer,
            &checked.gyrometer,
            &checked.accelerometer,
        ]
        .into_iter()
        .flatten()
        .map(|c| c.meta.date.trim().to_string())
        .filter(|d| !d.is_empty())
        .max()
        .unwrap_or(now);
        lib.entries
            .push(entry_for(&checked, id.clone(), date, json));
        self.write(&lib)?;
        Ok(id)
    }

    /// Makes `id` the active calibration (`None` = no calibration applied).
    pub fn set_active(&mut self, id: Option<&str>) -> Result<(), LibraryError> {
        let mut lib = self.load()?;
        if let Some(id) = id {
            if !lib.entries.iter().any(|e| e.id == id) {
                return Err(LibraryError::NotFound(id.to_string()));
            }
        }
        lib.active = id.map(str::to_string);
        self.write(&lib)
    }

    /// The active entry and its calibration, if one is selected.
    pub fn active(&self) -> Result<Option<(LibraryEntry, CalibrationSet)>, LibraryError> {
        let lib = self.load()?;
        let Some(id) = lib.active else {
            return Ok(None);
        };
        let entry = lib
            .entries
            .into_iter()
            .find(|e| e.id == id)
            .ok_or_else(|| LibraryError::NotFound(id.clone()))?;
        let set = calibration_file::from_json(&entry.calibration)
            .map_err(|err| LibraryError::Corrupt(format!("entry '{id}': {err}")))?;
        Ok(Some((entry, set)))
    }

    /// Renames an entry (and the name inside its calibration file).
    pub fn rename(&mut self, id: &str, name: &str) -> Result<(), LibraryError> {
        let name = name.trim();
        if name.is_empty() {
            return Err(LibraryError::EmptyName);
        }
        let mut lib = self.load()?;
        let entry = lib
            .entries
            .iter_mut()
            .find(|e| e.id == id)
            .ok_or_else(|| LibraryError::NotFound(id.to_string()))?;
        let mut set = calibration_file::from_json(&entry.calibration)
            .map_err(|err| LibraryError::Corrupt(format!("entry '{id}': {err}")))?;
        set.name = name.to_string();
        entry.calibration = calibration_file::to_json(&set);
        entry.name = set.name;
        self.write(&lib)
    }

    /// Deletes an entry (clearing the active selection if it was active); what was deleted comes back, so
    /// that `restore` can undo it.
    pub fn delete(&mut self, id: &str) -> Result<Deleted, LibraryError> {
        let mut lib = self.load()?;
        let index = lib
            .entries
            .iter()
            .position(|e| e.id == id)
            .ok_or_else(|| LibraryError::NotFound(id.to_string()))?;
        let entry = lib.entries.remove(index);
        let was_active = lib.active.as_deref() == Some(id);
        if was_active {
            lib.active = None;
        }
        self.write(&lib)?;
        Ok(Deleted {
            entry,
            index,
            was_active,
        })
    }

    /// Undoes a `delete`: the entry comes back with its id, at its place, active again if it was.
    /// Nothing changes if an entry with that id exists already (restored twice).
    pub fn restore(&mut self, deleted: &Deleted) -> Result<(), LibraryError> {
        let mut lib = self.load()?;
        if lib.entries.iter().any(|e| e.id == deleted.entry.id) {
            return Ok(());
        }
        let at = deleted.index.min(lib.entries.len());
        lib.entries.insert(at, deleted.entry.clone());
        if deleted.was_active {
            lib.active = Some(deleted.entry.id.clone());
        }
        self.write(&lib)
    }

    /// Throws the stored library away (the way out of `Corrupt`).
    pub fn reset(&mut self) -> Result<(), LibraryError> {
        self.store.remove(LIBRARY_KEY)?;
        Ok(())
    }

    /// The entry as a calibration file to download (`<name>.json`).
    pub fn export(&self, id: &str) -> Result<ExportFile, LibraryError> {
        let e = self.entry(id)?;
        Ok(ExportFile {
            file_name: format!("{}.json", file_stem(&e.name)),
            mime: "application/json",
            text: e.calibration,
        })
    }

    /// Imports a calibration file the user picked. Validated first (size, text, `calibration_file::from_json`);
    /// a bad file is rejected with the reason and the library is unchanged. Returns the new (or existing) id.
    pub fn import_file(&mut self, bytes: &[u8]) -> Result<String, LibraryError> {
        let set = parse_calibration_file(bytes)?;
        self.save(&set)
    }

    /// A link to `page_url` (any fragment replaced) that carries entry `id` in its fragment.
    pub fn share_link(&self, id: &str, page_url: &str) -> Result<String, LibraryError> {
        let e = self.entry(id)?;
        Ok(share::link(page_url, &e.calibration))
    }

    /// Imports the calibration a share link carries, given the page's `location.hash` (with or without '#').
    /// `Ok(None)` when the fragment carries no calibration; an unreadable one is `BadShareLink` and changes nothing.
    pub fn import_share_fragment(
        &mut self,
        fragment: &str,
    ) -> Result<Option<String>, LibraryError> {
        let Some(json) = share::calibration_from_fragment(fragment)? else {
            return Ok(None);
        };
        let set = calibration_file::from_json(&json)
            .map_err(|e| LibraryError::BadShareLink(e.to_string()))?;
        self.save(&set).map(Some)
    }
}

/// Validates the bytes of a calibration file the user picked, without touching any library.
pub fn parse_calibration_file(bytes: &[u8]) -> Result<CalibrationSet, LibraryError> {
    if bytes.len() > MAX_FILE_BYTES {
        return Err(LibraryError::TooLarge {
            bytes: bytes.len(),
            max: MAX_FILE_BYTES,
        });
    }
    let text = std::str::from_utf8(bytes).map_err(|_| LibraryError::NotText)?;
    calibration_file::from_json(text).map_err(|e| LibraryError::Invalid(e.to_string()))
}

/// `set` with every sensor's date cleared: two saves of one calibration at different times are the same.
fn without_dates(set: &CalibrationSet) -> CalibrationSet {
    let mut s = set.clone();
    for cal in [&mut s.magnetometer, &mut s.gyrometer, &mut s.accelerometer]
        .into_iter()
        .flatten()
    {
        cal.meta.date.clear();
    }
    s
}

fn next_id(lib: &mut StoredLibrary) -> String {
    let max = lib
        .entries
        .iter()
        .filter_map(|e| e.id.strip_prefix("cal-")?.parse::<u64>().ok())
        .max()
        .unwrap_or(0);
    let n = lib.next_id.max(max + 1);
    lib.next_id = n + 1;
    format!("cal-{n}")
}

fn entry_for(set: &CalibrationSet, id: String, date: String, json: String) -> LibraryEntry {
    let mut quality = BTreeMap::new();
    let mut methods = Vec::new();
    let mut sensors = Vec::new();
    for cal in [&set.magnetometer, &set.gyrometer, &set.accelerometer]
        .into_iter()
        .flatten()
    {
        let kind = cal.kind.name();
        sensors.push(kind.to_string());
        // meta.method starts with the method name ("improved: ellipsoid fit ..."); keep that word.
        let m = cal
            .meta
            .method
            .split(|c: char| !c.is_alphanumeric())
            .next()
            .unwrap_or("")
            .to_lowercase();
        if !m.is_empty() && !methods.contains(&m) {
            methods.push(m);
        }
        for (k, v) in &cal.meta.quality {
            // JSON has no NaN: keep only finite numbers so the stored library always reads back.
            if v.is_finite() {
                quality.insert(format!("{kind}.{k}"), *v);
            }
        }
    }
    let method = match methods.len() {
        0 => String::new(),
        1 => methods.remove(0),
        _ => "mixed".to_string(),
    };
    LibraryEntry {
        id,
        name: set.name.clone(),
        date,
        board: set.board.clone(),
        method,
        sensors,
        quality,
        calibration: json,
    }
}

/// A safe file name stem from a calibration name.
fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect::<String>();
    let s = s.trim_matches('_');
    if s.is_empty() {
        "calibration".to_string()
    } else {
        s.to_string()
    }
}

/// The current date-time, ISO 8601 UTC ("2026-12-12T22:40:00Z").
pub fn now_iso() -> String {
    #[cfg(target_arch = "wasm32")]
    {
        let d = js_sys::Date::new_0();
        String::from(d.to_iso_string())
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let secs = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs() as i64)
            .unwrap_or(0);
        iso_from_unix(secs)
    }
}

/// ISO 8601 UTC from Unix seconds (proleptic Gregorian calendar, days-from-civil inverse).
pub fn iso_from_unix(secs: i64) -> String {
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// A calibration set for tests (native and wasm): the thesis's 6.3.1 magnetometer distortion.
#[doc(hidden)]
pub fn sample_set(name: &str) -> CalibrationSet {
    use imu_core::calibration::{CalibrationMeta, SensorCalibration, SensorKind, SensorModel};
    use nalgebra::{Matrix3, Vector3};
    let t = Matrix3::new(1.376, 0.01, -0.04, 0.01, 0.98, -0.09, 0.04, -0.03, 0.8123);
    let model = SensorModel::try_new(t, Vector3::new(-21.5, 11.0, -50.3))
        .expect("the thesis model is invertible");
    let mut quality = BTreeMap::new();
    quality.insert("spread_pct".to_string(), 0.81);
    quality.insert("gaps_pct".to_string(), 3.0);
    let meta = CalibrationMeta {
        method: "improved: adjusted least-squares ellipsoid".into(),
        samples: 20000,
        passes: 2,
        quality,
        date: "2026-12-12T22:00:00Z".into(),
        notes: String::new(),
    };
    CalibrationSet {
        name: name.into(),
        board: "TM4C123 + CJMCU-10DOF".into(),
        magnetometer: Some(SensorCalibration::new(
            SensorKind::Magnetometer,
            model,
            meta,
        )),
        ..Default::default()
    }
}

/// The malformed calibration files every import path must reject (name, bytes), for native and wasm tests.
#[doc(hidden)]
pub fn malformed_files() -> Vec<(&'static str, Vec<u8>)> {
    let good = calibration_file::to_json(&sample_set("desk"));
    let truncated = good.as_bytes()[..good.len() / 2].to_vec();
    let wrong_version = good
        .replacen("\"version\": 1", "\"version\": 7", 1)
        .replacen("\"version\":1", "\"version\":7", 1);
    let nan = good.replacen("-21.5", "NaN", 1);
    let null_bias = good.replacen("-21.5", "null", 1);
    let two_by_three = {
        let mut v: serde_json::Value = serde_json::from_str(&good).expect("to_json writes JSON");
        v["magnetometer"]["T"] = serde_json::json!([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        v.to_string()
    };
    let bias4 = {
        let mut v: serde_json::Value = serde_json::from_str(&good).expect("to_json writes JSON");
        v["magnetometer"]["bias"] = serde_json::json!([1.0, 2.0, 3.0, 4.0]);
        v.to_string()
    };
    let mut huge = good.clone().into_bytes();
    huge.extend(std::iter::repeat_n(b' ', 10 * 1024 * 1024));
    vec![
        ("truncated", truncated),
        ("wrong version", wrong_version.into_bytes()),
        ("NaN", nan.into_bytes()),
        ("null bias", null_bias.into_bytes()),
        ("T 2x3", two_by_three.into_bytes()),
        ("bias of 4", bias4.into_bytes()),
        ("10 MB", huge),
        ("binary", vec![0xff, 0xfe, 0x00, 0x7b]),
        ("empty", Vec::new()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::storage::kv::MemoryStore;

    fn fixed() -> String {
        "2026-12-12T23:00:00Z".into()
    }

    #[test]
    fn an_undated_calibration_is_dated_when_saved_and_shared() {
        let mut lib = Library::with_clock(MemoryStore::new(), fixed);
        let mut set = sample_set("fresh");
        set.magnetometer.as_mut().unwrap().meta.date.clear();
        let id = lib.save(&set).unwrap();
        let file = lib.export(&id).unwrap();
        assert!(
            file.text.contains("\"date\": \"2026-12-12T23:00:00Z\""),
            "{}",
            file.text
        );
        assert!(!file.text.contains("\"date\": \"\""), "{}", file.text);
        // The share link carries the same dated file.
        let link = lib.share_link(&id, "http://127.0.0.1:8080/").unwrap();
        let json = share::calibration_from_fragment(&link[link.find('#').unwrap()..])
            .unwrap()
            .unwrap();
        let shared = calibration_file::from_json(&json).unwrap();
        assert_eq!(
            shared.magnetometer.unwrap().meta.date,
            "2026-12-12T23:00:00Z"
        );
        // Saving the same undated calibration again is no duplicate; a dated one keeps its date.
        assert_eq!(lib.save(&set).unwrap(), id);
        let old = lib.save(&sample_set("old")).unwrap();
        assert_eq!(
            lib.calibration(&old)
                .unwrap()
                .magnetometer
                .unwrap()
                .meta
                .date,
            "2026-12-12T22:00:00Z"
        );
    }

    #[test]
    fn delete_can_be_undone() {
        let mut lib = Library::with_clock(MemoryStore::new(), fixed);
        let a = lib.save(&sample_set("a")).unwrap();
        let b = lib.save(&sample_set("b")).unwrap();
        let c = lib.save(&sample_set("c")).unwrap();
        lib.set_active(Some(&b)).unwrap();
        let gone = lib.delete(&b).unwrap();
        assert_eq!((gone.index, gone.was_active), (1, true));
        assert!(lib.active().unwrap().is_none());
        lib.restore(&gone).unwrap();
        let ids: Vec<String> = lib.entries().unwrap().into_iter().map(|e| e.id).collect();
        assert_eq!(ids, vec![a.clone(), b.clone(), c.clone()]);
        assert_eq!(lib.active().unwrap().unwrap().0.id, b);
        // A second undo changes nothing; an undo after the others were deleted puts it first.
        lib.restore(&gone).unwrap();
        assert_eq!(lib.entries().unwrap().len(), 3);
        lib.delete(&a).unwrap();
        let gone_c = lib.delete(&c).unwrap();
        lib.delete(&b).unwrap();
        lib.restore(&gone_c).unwrap();
        assert_eq!(lib.entries().unwrap()[0].id, c);
        assert!(lib.active().unwrap().is_none());
    }

    #[test]
    fn save_select_rename_delete_round_trip() {
        let mut lib = Library::with_clock(MemoryStore::new(), fixed);
        let a = lib.save(&sample_set("desk")).unwrap();
        let b = lib.save(&sample_set("car")).unwrap();
        assert_eq!((a.as_str(), b.as_str()), ("cal-1", "cal-2"));
        assert_eq!(
            lib.save(&sample_set("desk")).unwrap(),
            a,
            "an identical calibration is not duplicated"
        );
        let e = lib.entry(&a).unwrap();
        assert_eq!(e.method, "improved");
        assert_eq!(e.sensors, vec!["magnetometer"]);
        assert_eq!(e.quality.get("magnetometer.spread_pct"), Some(&0.81));
        // The calibration's own date (sample_set's sensors were made at 22:00), not the save time (23:00).
        assert_eq!(e.date, "2026-12-12T22:00:00Z");
        assert_eq!(lib.calibration(&a).unwrap(), sample_set("desk"));

        lib.set_active(Some(&b)).unwrap();
        assert_eq!(lib.active().unwrap().unwrap().1.name, "car");
        lib.rename(&b, "  van ").unwrap();
        assert_eq!(lib.entry(&b).unwrap().name, "van");
        assert_eq!(
            lib.calibration(&b).unwrap().name,
            "van",
            "the file inside is renamed too"
        );
        assert_eq!(lib.rename(&b, "   "), Err(LibraryError::EmptyName));
        let f = lib.export(&b).unwrap();
        assert_eq!(f.file_name, "van.json");
        assert_eq!(calibration_file::from_json(&f.text).unwrap().name, "van");

        lib.delete(&b).unwrap();
        assert!(
            lib.active().unwrap().is_none(),
            "deleting the active entry clears the selection"
        );
        assert_eq!(lib.delete(&b), Err(LibraryError::NotFound(b.clone())));
        assert_eq!(lib.entries().unwrap().len(), 1);
        assert_eq!(
            lib.save(&sample_set("bus")).unwrap(),
            "cal-3",
            "the deleted id cal-2 is not reused"
        );
    }

    #[test]
    fn quota_failure_is_typed_and_changes_nothing() {
        let mut lib = Library::with_clock(MemoryStore::new(), fixed);
        let a = lib.save(&sample_set("desk")).unwrap();
        // Room for a few more bytes, not for a second entry.
        lib.store_mut().quota_bytes = Some(lib.store().used_bytes() + 200);
        let before = lib.load().unwrap();
        let err = lib
            .save(&sample_set(
                "a much longer name that no longer fits in the tiny store",
            ))
            .unwrap_err();
        assert_eq!(err, LibraryError::Storage(StorageError::QuotaExceeded));
        assert!(err.to_string().contains("QuotaExceededError"), "{err}");
        assert_eq!(lib.load().unwrap(), before);
        assert_eq!(lib.entries().unwrap()[0].id, a);
    }

    #[test]
    fn malformed_imports_are_rejected_with_a_reason() {
        let mut lib = Library::with_clock(MemoryStore::new(), fixed);
        lib.save(&sample_set("desk")).unwrap();
        let before = lib.store().clone();
        for (what, bytes) in malformed_files() {
            let err = lib.import_file(&bytes).expect_err(what);
            let msg = err.to_string();
            assert!(msg.contains("nothing was added"), "{what}: {msg}");
            assert_eq!(
                lib.store().get(LIBRARY_KEY).unwrap(),
                before.get(LIBRARY_KEY).unwrap(),
                "{what}"
            );
        }
        // A good file imports; the same file again is not duplicated.
        let good = calibration_file::to_json(&sample_set("shared"));
        let id = lib.import_file(good.as_bytes()).unwrap();
        assert_eq!(lib.import_file(good.as_bytes()).unwrap(), id);
        assert_eq!(lib.entries().unwrap().len(), 2);
    }

    #[test]
    fn corrupt_storage_is_reported_not_panicked() {
        let mut store = MemoryStore::new();
        store
            .set(LIBRARY_KEY, "{\"version\":1,\"entries\":[{\"id\":")
            .unwrap();
        let mut lib = Library::new(store);
        let err = lib.entries().unwrap_err();
        assert!(matches!(err, LibraryError::Corrupt(_)), "{err}");
        assert!(err.to_string().contains("Reset library"));
        assert!(matches!(
            lib.save(&sample_set("x")),
            Err(LibraryError::Corrupt(_))
        ));
        lib.reset().unwrap();
        assert!(lib.entries().unwrap().is_empty());
        let mut store = MemoryStore::new();
        store
            .set(
                LIBRARY_KEY,
                "{\"version\":9,\"entries\":[],\"active\":null}",
            )
            .unwrap();
        assert!(Library::new(store)
            .entries()
            .unwrap_err()
            .to_string()
            .contains("another imu-lab version"));
    }

    #[test]
    fn share_link_imports_on_open() {
        let mut sender = Library::with_clock(MemoryStore::new(), fixed);
        let id = sender.save(&sample_set("desk")).unwrap();
        let url = sender
            .share_link(&id, "http://127.0.0.1:8080/index.html#live")
            .unwrap();
        let hash = &url[url.find('#').unwrap()..];
        let mut receiver = Library::with_clock(MemoryStore::new(), fixed);
        let got = receiver.import_share_fragment(hash).unwrap().unwrap();
        assert_eq!(receiver.calibration(&got).unwrap(), sample_set("desk"));
        assert_eq!(
            receiver.import_share_fragment(hash).unwrap(),
            Some(got),
            "reopening the link does not duplicate"
        );
        assert_eq!(receiver.import_share_fragment("#live").unwrap(), None);
        let bad = share::link("http://x/", "{\"version\": 1}");
        let err = receiver
            .import_share_fragment(&bad[bad.find('#').unwrap()..])
            .unwrap_err();
        assert!(matches!(err, LibraryError::BadShareLink(_)), "{err}");
        // A link that is not base64url at all: the link's reason in the library's sentence.
        let err = receiver.import_share_fragment("#cal=***").unwrap_err();
        assert!(
            matches!(&err, LibraryError::BadShareLink(r) if r.starts_with("not base64url"))
                && err.to_string().contains("ask for a new link"),
            "{err}"
        );
        assert_eq!(receiver.entries().unwrap().len(), 1);
    }

    #[test]
    fn iso_dates() {
        assert_eq!(iso_from_unix(0), "1970-01-01T00:00:00Z");
        assert_eq!(iso_from_unix(1_800_000_000), "2027-01-15T08:00:00Z");
        assert_eq!(iso_from_unix(951_782_400), "2000-02-29T00:00:00Z");
    }
}
