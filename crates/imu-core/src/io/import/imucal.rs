//! imucal (mad-lab-fau) sessions, the two kinds in its repository:
//!
//! - the **annotated session**: `part,samples,acc_x..z,gyr_x..z` in raw sensor counts at 204.8 Hz, rows
//!   grouped by part label (not in time order). [`read_annotated`] sorts the rows by sample number and keeps
//!   the **raw counts** in the recording's acc and gyr columns (t = sample / 204.8 Hz), so a calibration can be
//!   compared with imucal's Ferraris result in its own units (counts per m/s^2, counts). The part labels
//!   (`x_p, x_a, ..., z_rot`) become ranges of recording indices.
//! - the **Ferraris example session**: `n_samples,gyr_x..z (deg/s),acc_x..z (m/s^2)` at 102.4 Hz, with its
//!   section list JSON `{ "x_p": {"start": s, "end": e}, ... }` (end exclusive, as pandas slices it).
//!   [`read_ferraris`] converts to SI (deg/s -> rad/s).

use super::{number, vec3, ImportError, Table, DEG_TO_RAD};
use crate::io::recording::{Recording, Sample};
use nalgebra::Vector3;
use std::ops::Range;

/// Sample rate of the annotated session, Hz.
pub const ANNOTATED_RATE_HZ: f64 = 204.8;
/// Sample rate of the Ferraris example session, Hz.
pub const FERRARIS_RATE_HZ: f64 = 102.4;

const ANNOTATED: &str = "imucal annotated session";
const FERRARIS: &str = "imucal Ferraris session";
const ANNOTATED_HEADER: [&str; 8] = [
    "part", "samples", "acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z",
];
const FERRARIS_HEADER: [&str; 7] = [
    "n_samples",
    "gyr_x",
    "gyr_y",
    "gyr_z",
    "acc_x",
    "acc_y",
    "acc_z",
];

/// The units of an imucal session's acc and gyr columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImucalUnits {
    /// Raw sensor counts (annotated session): acc about 2040 counts per g, gyr counts.
    RawCounts,
    /// SI: acc m/s^2, gyr rad/s (Ferraris example session).
    Si,
}

/// An imucal session with its part (section) labels.
#[derive(Debug, Clone, PartialEq)]
pub struct ImucalSession {
    /// acc and gyr in `units`; t_s = sample number / rate.
    pub recording: Recording,
    /// Part label and the recording indices it covers, in time order. A label whose rows are not contiguous
    /// appears once per contiguous run.
    pub parts: Vec<(String, Range<usize>)>,
    pub units: ImucalUnits,
    /// Sample rate, Hz.
    pub rate_hz: f64,
}

impl ImucalSession {
    /// The first range labelled `name`.
    pub fn part(&self, name: &str) -> Option<Range<usize>> {
        self.parts
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, r)| r.clone())
    }

    /// The recording restricted to part `name`.
    pub fn part_recording(&self, name: &str) -> Option<Recording> {
        self.part(name).map(|r| self.recording.slice(r))
    }
}

/// True when a header line is an annotated session's.
pub fn looks_like_annotated(first_line: &str) -> bool {
    first_line
        .to_ascii_lowercase()
        .replace(' ', "")
        .starts_with("part,samples,acc_x")
}

/// True when a header line is the Ferraris example's.
pub fn looks_like_ferraris(first_line: &str) -> bool {
    first_line
        .to_ascii_lowercase()
        .replace(' ', "")
        .starts_with("n_samples,gyr_x")
}

/// One row of an annotated session: (sample number, line, part label, acc counts, gyr counts).
type AnnotatedRow = (u64, u64, String, Vector3<f64>, Vector3<f64>);

/// Reads an annotated session, keeping raw counts (see the module doc).
pub fn read_annotated(text: &str) -> Result<ImucalSession, ImportError> {
    let mut table = Table::open(ANNOTATED, text, &ANNOTATED_HEADER)?;
    let header = table.header.clone();
    let mut rows: Vec<AnnotatedRow> = Vec::new();
    while let Some((line, row)) = table.next_row(ANNOTATED_HEADER.len())? {
        let label = row[0].to_string();
        if label.is_empty() {
            return Err(ImportError::Invalid(format!(
                "{ANNOTATED}, line {line}: the part label is empty; every row needs a part name such as x_p"
            )));
        }
        let s = number(ANNOTATED, line, "samples", &row[1])?;
        if s < 0.0 || s.fract() != 0.0 || s > 1e12 {
            return Err(ImportError::Invalid(format!(
                "{ANNOTATED}, line {line}: samples = {s} is not a sample number (a whole number from 0)"
            )));
        }
        let acc = vec3(ANNOTATED, line, &header, row, 2)?;
        let gyr = vec3(ANNOTATED, line, &header, row, 5)?;
        rows.push((s as u64, line, label, acc, gyr));
    }
    if rows.is_empty() {
        return Err(ImportError::NoSamples { format: ANNOTATED });
    }
    rows.sort_by_key(|r| r.0);
    let mut recording = Recording::with_columns(true, true, false, false);
    let mut parts: Vec<(String, Range<usize>)> = Vec::new();
    for (i, (s, line, label, acc, gyr)) in rows.into_iter().enumerate() {
        if let Some(&last) = recording.t_s.last() {
            if (s as f64 / ANNOTATED_RATE_HZ) <= last {
                return Err(ImportError::Invalid(format!(
                    "{ANNOTATED}, line {line}: sample {s} appears twice; each sample number may appear once"
                )));
            }
        }
        super::push_sample(
            ANNOTATED,
            &mut recording,
            Sample::inertial(s as f64 / ANNOTATED_RATE_HZ, acc, gyr),
        )?;
        match parts.last_mut() {
            Some((name, r)) if *name == label => r.end = i + 1,
            _ => parts.push((label, i..i + 1)),
        }
    }
    Ok(ImucalSession {
        recording,
        parts,
        units: ImucalUnits::RawCounts,
        rate_hz: ANNOTATED_RATE_HZ,
    })
}

/// Reads the Ferraris example session in SI, with its section list JSON if given.
pub fn read_ferraris(
    text: &str,
    sections_json: Option<&str>,
) -> Result<ImucalSession, ImportError> {
    let mut table = Table::open(FERRARIS, text, &FERRARIS_HEADER)?;
    let header = table.header.clone();
    let mut recording = Recording::with_columns(true, true, false, false);
    let mut sample_numbers: Vec<u64> = Vec::new();
    while let Some((line, row)) = table.next_row(FERRARIS_HEADER.len())? {
        let s = number(FERRARIS, line, "n_samples", &row[0])?;
        if s < 0.0 || s.fract() != 0.0 || s > 1e12 {
            return Err(ImportError::Invalid(format!(
                "{FERRARIS}, line {line}: n_samples = {s} is not a sample number (a whole number from 0)"
            )));
        }
        let gyr = vec3(FERRARIS, line, &header, row, 1)? * DEG_TO_RAD;
        let acc = vec3(FERRARIS, line, &header, row, 4)?;
        let t = s / FERRARIS_RATE_HZ;
        if let Some(&last) = recording.t_s.last() {
            if t <= last {
                return Err(ImportError::TimeBackwards {
                    format: FERRARIS,
                    line,
                    t_s: t,
                });
            }
        }
        super::push_sample(FERRARIS, &mut recording, Sample::inertial(t, acc, gyr))?;
        sample_numbers.push(s as u64);
    }
    if recording.is_empty() {
        return Err(ImportError::NoSamples { format: FERRARIS });
    }
    let parts = match sections_json {
        Some(json) => sections(json, &sample_numbers)?,
        None => Vec::new(),
    };
    Ok(ImucalSession {
        recording,
        parts,
        units: ImucalUnits::Si,
        rate_hz: FERRARIS_RATE_HZ,
    })
}

/// Parses imucal's section list `{name: {start, end}}` (sample numbers, end exclusive) into index ranges,
/// sorted by start.
fn sections(
    json: &str,
    sample_numbers: &[u64],
) -> Result<Vec<(String, Range<usize>)>, ImportError> {
    let value: serde_json::Value = serde_json::from_str(json).map_err(|e| {
        ImportError::SectionList(format!(
            "it is not valid JSON ({e}); it should look like {{\"x_p\": {{\"start\": 540, \"end\": 1271}}, ...}}"
        ))
    })?;
    let obj = value.as_object().ok_or_else(|| {
        ImportError::SectionList(
            "it should be a JSON object of sections {\"x_p\": {\"start\": ..., \"end\": ...}, ...}"
                .into(),
        )
    })?;
    let index_of = |s: u64| sample_numbers.partition_point(|&n| n < s);
    let mut out = Vec::new();
    for (name, sec) in obj {
        let field = |key: &str| -> Result<u64, ImportError> {
            sec.get(key).and_then(|v| v.as_u64()).ok_or_else(|| {
                ImportError::SectionList(format!(
                    "section '{name}' needs a whole-number '{key}' sample"
                ))
            })
        };
        let (start, end) = (field("start")?, field("end")?);
        if end <= start {
            return Err(ImportError::SectionList(format!(
                "section '{name}' ends (sample {end}) before it starts (sample {start})"
            )));
        }
        let last = sample_numbers.last().copied().unwrap_or(0);
        if end > last + 1 {
            return Err(ImportError::SectionList(format!(
                "section '{name}' ends at sample {end} but the session has samples up to {last}: is this the list of another session?"
            )));
        }
        out.push((name.clone(), index_of(start)..index_of(end)));
    }
    out.sort_by_key(|(_, r)| r.start);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn annotated_rows_are_sorted_and_parts_kept() {
        let text = "part,samples,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z\n\
                    x_a,2,-2052,-28,-73,1,0,-5\n\
                    x_a,3,-2059,-29,-77,2,-3,-5\n\
                    x_p,0,2040,1,2,0,0,0\n\
                    x_p,1,2041,1,2,0,0,0\n";
        let s = read_annotated(text).unwrap();
        assert_eq!(s.units, ImucalUnits::RawCounts);
        assert_eq!(s.parts, vec![("x_p".into(), 0..2), ("x_a".into(), 2..4)]);
        let acc = s.recording.acc.as_ref().unwrap();
        assert_eq!(acc[0].x, 2040.0, "raw counts are kept");
        assert_eq!(acc[3], Vector3::new(-2059.0, -29.0, -77.0));
        assert!((s.recording.t_s[3] - 3.0 / 204.8).abs() < 1e-15);
        assert_eq!(s.part("x_a"), Some(2..4));
        let dup = "part,samples,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z\nx_a,2,1,1,1,1,1,1\nx_p,2,1,1,1,1,1,1\n";
        assert!(read_annotated(dup)
            .unwrap_err()
            .to_string()
            .contains("appears twice"));
    }

    #[test]
    fn ferraris_converts_deg_and_maps_sections() {
        let text = "n_samples,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n0,180,0,0,9.8,0,0\n1,0,90,0,9.8,0,0\n2,0,0,0,0,9.8,0\n3,0,0,0,0,9.8,0\n";
        let s = read_ferraris(
            text,
            Some(r#"{"y_p":{"start":2,"end":4},"x_p":{"start":0,"end":2}}"#),
        )
        .unwrap();
        assert_eq!(s.parts, vec![("x_p".into(), 0..2), ("y_p".into(), 2..4)]);
        let g = s.recording.gyr.as_ref().unwrap();
        assert!((g[0].x - std::f64::consts::PI).abs() < 1e-15);
        assert!((s.recording.t_s[1] - 1.0 / 102.4).abs() < 1e-15);
        let e = read_ferraris(text, Some(r#"{"x_p":{"start":0,"end":99}}"#)).unwrap_err();
        assert!(e.to_string().contains("another session"), "{e}");
        let e = read_ferraris(text, Some("[1,2]")).unwrap_err();
        assert!(matches!(e, ImportError::SectionList(_)));
        let e = read_ferraris(text, Some(r#"{"x_p":{"start":"a","end":2}}"#)).unwrap_err();
        assert!(e.to_string().contains("'start'"), "{e}");
    }
}
