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

/// What an exported recording says about itself in its comment lines (`docs/recording-format.md`).
#[derive(Debug, Clone, PartialEq)]
pub struct ExportInfo {
    /// The board or file it came from (`provenance`): read back as the file's source on import.
    pub source: String,
    /// "raw" or "calibrated with NAME (date)".
    pub calibration: String,
    /// When it is exported, ISO 8601 UTC ("2026-12-20T23:50:00.000Z").
    pub exported_utc: String,
}

/// The clock resolution of the board's time stamps, s: the wire protocol's `dt_us` counts microseconds.
pub const CLOCK_RESOLUTION_S: f64 = 1e-6;

/// `t` rounded to `CLOCK_RESOLUTION_S` (so 0.005000000000000782 is written 0.005).
fn round_to_clock(t: f64) -> f64 {
    (t / CLOCK_RESOLUTION_S).round() * CLOCK_RESOLUTION_S
}

/// A safe file-name part: letters, digits and '-' (runs of anything else become one '-').
fn slug(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    let out = out.trim_matches('-');
    out.chars()
        .take(48)
        .collect::<String>()
        .trim_end_matches('-')
        .to_string()
}

/// A recording as the canonical CSV file, its clock starting at t_s = 0 (the board's clock counts from the
/// connection, so a recording made a minute in would otherwise start at 60 s) and rounded to the clock's
/// resolution (1 us) where that keeps every time stamp distinct; comment lines say its source, rate and
/// calibration. File name `imu-lab-<source>-<raw|calibrated>-<date>.csv`.
pub fn export_csv(rec: &Recording, info: &ExportInfo) -> ExportFile {
    let mut out = rec.clone();
    if let Some(&t0) = rec.t_s.first() {
        let rounded: Vec<f64> = rec.t_s.iter().map(|t| round_to_clock(t - t0)).collect();
        let distinct = rounded.windows(2).all(|w| w[1] > w[0]);
        out.t_s = if distinct {
            rounded
        } else {
            rec.t_s.iter().map(|t| t - t0).collect()
        };
    }
    let rate = match rec.median_dt_s() {
        Some(dt) if dt > 0.0 => format!(
            "{:.1} Hz (median sample interval {:.3} ms)",
            1.0 / dt,
            dt * 1e3
        ),
        _ => "unknown (fewer than two samples)".into(),
    };
    let calibrated = info.calibration != "raw";
    let mut text = String::new();
    text.push_str("# imu-lab recording (docs/recording-format.md)\n");
    text.push_str(&format!("# source: {}\n", info.source.replace('\n', " ")));
    text.push_str(&format!("# rate: {rate}\n"));
    text.push_str(&format!(
        "# calibration: {}\n",
        if calibrated {
            format!(
                "{}: each sensor corrected by its model, a = T (a_m - b)",
                info.calibration.replace('\n', " ")
            )
        } else {
            "raw (as measured, no calibration applied)".to_string()
        }
    ));
    text.push_str(&format!(
        "# exported: {}; samples: {}; t_s from the first sample, rounded to the clock's 1 us\n",
        info.exported_utc,
        rec.len()
    ));
    text.push_str(&imu_core::io::recording_csv::write_csv(&out));
    let date = info
        .exported_utc
        .get(..16)
        .unwrap_or("")
        .replace([':', 'T'], "-");
    let source = slug(&info.source);
    let mut stem = String::from("imu-lab");
    for part in [
        source.as_str(),
        if calibrated { "calibrated" } else { "raw" },
        date.as_str(),
    ] {
        if !part.is_empty() {
            stem.push('-');
            stem.push_str(part);
        }
    }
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

    fn info(calibration: &str) -> ExportInfo {
        ExportInfo {
            source: "simulated board (thesis's sensor errors, 6.3)".into(),
            calibration: calibration.into(),
            exported_utc: "2026-12-20T23:50:12.000Z".into(),
        }
    }

    #[test]
    fn csv_round_trip_and_typed_import_error() {
        let csv = "t_s,acc_x,acc_y,acc_z\n0,0,0,9.81\n0.01,0,0.1,9.8\n";
        let imp = import_recording("a.csv", csv.as_bytes()).unwrap();
        assert_eq!(imp.recording.len(), 2);
        let out = export_csv(&imp.recording, &info("raw"));
        assert_eq!(
            out.file_name,
            "imu-lab-simulated-board-thesis-s-sensor-errors-6-3-raw-2026-12-20-23-50.csv"
        );
        // The comment lines are read past by the core's reader and by the format detection.
        let back = import_recording("b.csv", out.text.as_bytes()).unwrap();
        assert_eq!(back.recording, imp.recording);
        assert_eq!(back.format, imu_core::io::import::Format::Canonical);
        let e = import_recording("x.bin", &[0xff, 0x00, 0x12]).unwrap_err();
        assert!(e.to_string().starts_with("x.bin: "), "{e}");
    }

    /// Issue 18 item 6: comment lines with source, rate and calibration; the source is read back as the
    /// file's board (`provenance::file_source`); t_s without float noise.
    #[test]
    fn export_says_source_rate_and_calibration_and_rounds_the_clock() {
        // 200 Hz from an accumulated clock, as the link builds it: 0.005 + 0.005 + ... carries float noise.
        let mut rec = Recording::with_columns(true, false, false, false);
        let mut t = 61.5;
        for i in 0..5 {
            rec.push(imu_core::Sample {
                t_s: t,
                acc: Some(nalgebra::Vector3::new(0.0, 0.0, 9.81 + i as f64 * 0.01)),
                ..Default::default()
            })
            .unwrap();
            t += 0.005;
        }
        assert_ne!(format!("{}", rec.t_s[1] - rec.t_s[0]), "0.005");
        let out = export_csv(&rec, &info("calibrated with desk (2026-12-20 21:05 UTC)"));
        let lines: Vec<&str> = out.text.lines().collect();
        assert_eq!(
            lines[1],
            "# source: simulated board (thesis's sensor errors, 6.3)"
        );
        assert_eq!(
            lines[2],
            "# rate: 200.0 Hz (median sample interval 5.000 ms)"
        );
        assert!(
            lines[3].starts_with("# calibration: calibrated with desk (2026-12-20 21:05 UTC)"),
            "{}",
            lines[3]
        );
        assert!(
            out.file_name.contains("-calibrated-2026-12-20-23-50"),
            "{}",
            out.file_name
        );
        let data: Vec<&str> = lines
            .iter()
            .filter(|l| !l.starts_with('#'))
            .copied()
            .collect();
        assert_eq!(data[0], "t_s,acc_x,acc_y,acc_z");
        let times: Vec<&str> = data[1..]
            .iter()
            .map(|l| l.split(',').next().unwrap())
            .collect();
        assert_eq!(times, ["0", "0.005", "0.01", "0.015", "0.02"]);
        assert_eq!(
            crate::provenance::file_source(
                imu_core::io::import::Format::Canonical,
                out.text.as_bytes()
            ),
            "simulated board (thesis's sensor errors, 6.3)"
        );
        let back = import_recording("back.csv", out.text.as_bytes())
            .unwrap()
            .recording;
        assert_eq!(back.acc, rec.acc);
        assert!((back.t_s[4] - 0.02).abs() < 1e-15);
    }

    #[test]
    fn export_keeps_full_precision_where_rounding_would_merge_time_stamps() {
        let csv = "t_s,acc_x,acc_y,acc_z\n0,0,0,9.81\n0.0000001,0,0.1,9.8\n0.0000002,0,0.2,9.79\n";
        let rec = import_recording("fast.csv", csv.as_bytes())
            .unwrap()
            .recording;
        let back = import_recording("back.csv", export_csv(&rec, &info("raw")).text.as_bytes())
            .unwrap()
            .recording;
        assert_eq!(back.t_s, rec.t_s);
    }
}
