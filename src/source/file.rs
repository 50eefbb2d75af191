//! Recordings from and to files: import with `imu_core::io::import::import_any` (canonical CSV, imucal, x-io,
//! PyShoe, imu_tk, MotionCal), export as the canonical CSV (`imu_core::io::recording_csv::write_csv`), and the
//! browser helpers to read a picked `File` and to download text as a file.

use super::SourceError;
use crate::storage::ExportFile;
use imu_core::io::import::{import_any, Imported};
use imu_core::Recording;

/// Imports a recording file the user picked (format auto-detected).
pub fn import_recording(file_name: &str, bytes: &[u8]) -> Result<Imported, SourceError> {
    import_any(file_name, bytes).map_err(|e| SourceError::Import(format!("{file_name}: {e}")))
}

/// A recording as the canonical CSV file, `<stem>.csv`, its clock starting at t_s = 0 (the board's clock
/// counts from the connection, so a recording made a minute in would otherwise start at 60 s).
pub fn export_csv(rec: &Recording, stem: &str) -> ExportFile {
    let text = match rec.t_s.first() {
        Some(&t0) if t0 != 0.0 => {
            let mut shifted = rec.clone();
            shifted.t_s.iter_mut().for_each(|t| *t -= t0);
            imu_core::io::recording_csv::write_csv(&shifted)
        }
        _ => imu_core::io::recording_csv::write_csv(rec),
    };
    ExportFile {
        file_name: format!("{stem}.csv"),
        mime: "text/csv",
        text,
    }
}

/// The bytes of a file from an `<input type="file">`.
#[cfg(target_arch = "wasm32")]
pub async fn read_file(file: &web_sys::File) -> Result<Vec<u8>, SourceError> {
    let buf = wasm_bindgen_futures::JsFuture::from(file.array_buffer())
        .await
        .map_err(|e| {
            SourceError::Import(format!(
                "the file could not be read ({})",
                crate::storage::js_error_text(&e)
            ))
        })?;
    Ok(js_sys::Uint8Array::new(&buf).to_vec())
}

/// Offers `file` as a download (a Blob URL clicked through a temporary `<a download>`).
#[cfg(target_arch = "wasm32")]
pub fn download(file: &ExportFile) -> Result<(), String> {
    use wasm_bindgen::JsCast;
    let text = |e: wasm_bindgen::JsValue| crate::storage::js_error_text(&e);
    let parts = js_sys::Array::of1(&wasm_bindgen::JsValue::from_str(&file.text));
    let opts = web_sys::BlobPropertyBag::new();
    opts.set_type(file.mime);
    let blob = web_sys::Blob::new_with_str_sequence_and_options(&parts, &opts).map_err(text)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(text)?;
    let doc = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document")?;
    let a: web_sys::HtmlAnchorElement = doc
        .create_element("a")
        .map_err(text)?
        .dyn_into()
        .map_err(|_| "not an anchor")?;
    a.set_href(&url);
    a.set_download(&file.file_name);
    a.click();
    web_sys::Url::revoke_object_url(&url).map_err(text)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trip_and_typed_import_error() {
        let csv = "t_s,acc_x,acc_y,acc_z\n0,0,0,9.81\n0.01,0,0.1,9.8\n";
        let imp = import_recording("a.csv", csv.as_bytes()).unwrap();
        assert_eq!(imp.recording.len(), 2);
        let out = export_csv(&imp.recording, "a");
        assert_eq!(out.file_name, "a.csv");
        assert_eq!(
            import_recording("b.csv", out.text.as_bytes())
                .unwrap()
                .recording,
            imp.recording
        );
        let e = import_recording("x.bin", &[0xff, 0x00, 0x12]).unwrap_err();
        assert!(e.to_string().starts_with("x.bin: "), "{e}");
    }

    #[test]
    fn export_starts_the_clock_at_zero() {
        // A recording made 61.5 s after the board connected, 100 Hz.
        let csv = "t_s,acc_x,acc_y,acc_z\n61.5,0,0,9.81\n61.51,0,0.1,9.8\n61.52,0,0.2,9.79\n";
        let rec = import_recording("late.csv", csv.as_bytes())
            .unwrap()
            .recording;
        assert_eq!(rec.t_s[0], 61.5);
        let out = export_csv(&rec, "late");
        let back = import_recording("back.csv", out.text.as_bytes())
            .unwrap()
            .recording;
        assert_eq!(back.t_s[0], 0.0);
        assert!((back.t_s[2] - 0.02).abs() < 1e-12, "{:?}", back.t_s);
        assert_eq!(back.acc, rec.acc);
    }
}
