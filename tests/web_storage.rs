//! The calibration library on the browser's real localStorage: round trip, quota failure (setItem made to
//! throw QuotaExceededError), malformed imports rejected with the library unchanged, share links. Headless Chromium.
#![cfg(target_arch = "wasm32")]

use imu_lab_web::storage::library::{malformed_files, sample_set};
use imu_lab_web::storage::{
    KeyValueStore, Library, LibraryError, LocalStorage, StorageError, LIBRARY_KEY,
};
use wasm_bindgen::prelude::*;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen(module = "/tests/js/fake_storage.js")]
extern "C" {
    fn fill_storage_quota();
    fn restore_storage_quota();
}

fn fresh() -> Library<LocalStorage> {
    let mut store = LocalStorage::open().unwrap();
    store.remove(LIBRARY_KEY).unwrap();
    Library::new(store)
}

fn raw() -> Option<String> {
    web_sys::window()
        .unwrap()
        .local_storage()
        .unwrap()
        .unwrap()
        .get_item(LIBRARY_KEY)
        .unwrap()
}

#[wasm_bindgen_test]
fn local_storage_round_trip_survives_a_new_page() {
    let mut lib = fresh();
    let id = lib.save(&sample_set("desk")).unwrap();
    lib.set_active(Some(&id)).unwrap();
    lib.rename(&id, "desk, tumbled").unwrap();
    // A new Library over localStorage is what a reloaded page sees.
    let again = Library::new(LocalStorage::open().unwrap());
    let entries = again.entries().unwrap();
    assert_eq!(entries.len(), 1);
    assert_eq!(entries[0].name, "desk, tumbled");
    // Dated by the calibration itself (sample_set's sensors), not by when it was saved here.
    assert_eq!(entries[0].date, "2026-12-12T22:00:00Z");
    let (entry, set) = again.active().unwrap().unwrap();
    assert_eq!(entry.id, id);
    let mag = set.magnetometer.unwrap();
    assert_eq!(
        mag.model.bias,
        sample_set("x").magnetometer.unwrap().model.bias,
        "numbers are exact after the trip"
    );
    assert!(raw().unwrap().contains("\"version\":1"));
}

#[wasm_bindgen_test]
fn quota_exceeded_is_a_typed_error_and_nothing_changes() {
    let mut lib = fresh();
    lib.save(&sample_set("desk")).unwrap();
    let before = raw();
    fill_storage_quota();
    let err = lib.save(&sample_set("car"));
    let rename = lib.rename("cal-1", "other");
    restore_storage_quota();
    assert_eq!(err, Err(LibraryError::Storage(StorageError::QuotaExceeded)));
    assert_eq!(
        rename,
        Err(LibraryError::Storage(StorageError::QuotaExceeded))
    );
    assert!(err
        .unwrap_err()
        .to_string()
        .contains("storage for this site is full"));
    assert_eq!(raw(), before);
    assert_eq!(lib.entries().unwrap().len(), 1);
    assert_eq!(lib.entries().unwrap()[0].name, "desk");
}

#[wasm_bindgen_test]
fn malformed_calibration_files_are_rejected_and_the_library_is_unchanged() {
    let mut lib = fresh();
    lib.save(&sample_set("desk")).unwrap();
    let before = raw();
    let files = malformed_files();
    assert!(
        files.iter().any(|(_, b)| b.len() > 10 * 1024 * 1024),
        "includes a 10 MB file"
    );
    for (what, bytes) in files {
        let err = lib.import_file(&bytes).expect_err(what).to_string();
        assert!(err.contains("nothing was added"), "{what}: {err}");
        assert_eq!(raw(), before, "{what} changed the library");
    }
}

#[wasm_bindgen_test]
fn share_link_round_trip_and_corrupt_storage() {
    let mut lib = fresh();
    let id = lib.save(&sample_set("desk")).unwrap();
    let link = lib
        .share_link(&id, "http://127.0.0.1:8080/#library")
        .unwrap();
    lib.reset().unwrap();
    let hash = &link[link.find('#').unwrap()..];
    let got = lib.import_share_fragment(hash).unwrap().unwrap();
    assert_eq!(lib.calibration(&got).unwrap(), sample_set("desk"));

    web_sys::window()
        .unwrap()
        .local_storage()
        .unwrap()
        .unwrap()
        .set_item(LIBRARY_KEY, "{not json")
        .unwrap();
    let err = lib.entries().unwrap_err();
    assert!(matches!(err, LibraryError::Corrupt(_)), "{err}");
    lib.reset().unwrap();
    assert!(lib.entries().unwrap().is_empty());
}
