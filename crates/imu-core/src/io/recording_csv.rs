//! The canonical recording CSV: the interchange format of the CLI and the app (docs/recording-format.md).
//!
//! Header `t_s,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z,mag_x,mag_y,mag_z,temp_c`, in s, m/s^2, rad/s, uT, degC.
//! A sensor that is absent leaves its columns out; a sensor group is all three axes or none. Columns may come
//! in any order; lines starting with `#` are comments. Reading is strict: an unknown column, a cell that is not
//! a finite number or a time that does not increase is an error naming the line and the column.

use crate::io::recording::{Recording, RecordingError, Sample};
use nalgebra::Vector3;
use thiserror::Error;

/// The canonical column names, in the order `write_csv` writes them.
pub const COLUMNS: [&str; 11] = [
    "t_s", "acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z", "mag_x", "mag_y", "mag_z",
    "temp_c",
];

/// Why a recording CSV could not be read, said so the user knows what to fix.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CsvError {
    #[error("the file is empty: a recording CSV starts with the header line t_s,acc_x,acc_y,acc_z,... followed by one line per sample")]
    Empty,
    #[error("the file has a header but no samples: record or export some samples first")]
    NoSamples,
    #[error(
        "the header has no t_s column: a recording CSV needs time in seconds in a column named t_s"
    )]
    MissingTime,
    #[error("header column {column} '{name}' is not a recording column: use only {}", COLUMNS.join(", "))]
    UnknownColumn { column: usize, name: String },
    #[error("header column {column} '{name}' appears twice: each column may appear once")]
    DuplicateColumn { column: usize, name: String },
    #[error("the header has {present} but not {missing}: a sensor's three axes come together or not at all")]
    PartialGroup {
        present: &'static str,
        missing: &'static str,
    },
    #[error("line {line} has {found} values but the header has {expected} columns: every line needs one value per column")]
    FieldCount {
        line: u64,
        found: usize,
        expected: usize,
    },
    #[error("line {line}, column {column}: '{value}' is not a number; write plain decimal numbers such as -9.81 or 1.5e-3")]
    NotANumber {
        line: u64,
        column: &'static str,
        value: String,
    },
    #[error("line {line}, column {column}: '{value}' is not a finite number; remove or repair that line")]
    NotFinite {
        line: u64,
        column: &'static str,
        value: String,
    },
    #[error("line {line}: time {t_s} s does not increase after the previous line; timestamps must be strictly increasing")]
    TimeNotIncreasing { line: u64, t_s: f64 },
    #[error("line {line}: the CSV is malformed ({message}); check the quoting and the separators (commas)")]
    Malformed { line: u64, message: String },
    #[error("line {line}: {source}")]
    Recording { line: u64, source: RecordingError },
}

/// Which recording fields the columns of a file map to.
#[derive(Clone, Copy)]
enum Field {
    T,
    Acc(usize),
    Gyr(usize),
    Mag(usize),
    Temp,
}

fn field_of(name: &str) -> Option<(Field, &'static str)> {
    let i = COLUMNS.iter().position(|c| *c == name)?;
    let f = match i {
        0 => Field::T,
        1..=3 => Field::Acc(i - 1),
        4..=6 => Field::Gyr(i - 4),
        7..=9 => Field::Mag(i - 7),
        _ => Field::Temp,
    };
    Some((f, COLUMNS[i]))
}

/// Reads a canonical recording CSV (SI units, as in the module doc).
pub fn read_csv(text: &str) -> Result<Recording, CsvError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.trim().is_empty() {
        return Err(CsvError::Empty);
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let header = reader.headers().map_err(|e| malformed(&e, 1))?.clone();
    if header.iter().all(|h| h.is_empty()) {
        return Err(CsvError::Empty);
    }
    let mut fields: Vec<(Field, &'static str)> = Vec::with_capacity(header.len());
    let mut seen = [false; 11];
    for (k, name) in header.iter().enumerate() {
        let (f, canonical) = field_of(name).ok_or_else(|| CsvError::UnknownColumn {
            column: k + 1,
            name: name.to_string(),
        })?;
        let idx = COLUMNS.iter().position(|c| *c == canonical).unwrap_or(0);
        if seen[idx] {
            return Err(CsvError::DuplicateColumn {
                column: k + 1,
                name: name.to_string(),
            });
        }
        seen[idx] = true;
        fields.push((f, canonical));
    }
    if !seen[0] {
        return Err(CsvError::MissingTime);
    }
    let group = |base: usize| -> Result<bool, CsvError> {
        let have: Vec<bool> = (0..3).map(|a| seen[base + a]).collect();
        if have.iter().all(|&h| h) {
            return Ok(true);
        }
        if let Some(p) = have.iter().position(|&h| h) {
            let m = have.iter().position(|&h| !h).unwrap_or(0);
            return Err(CsvError::PartialGroup {
                present: COLUMNS[base + p],
                missing: COLUMNS[base + m],
            });
        }
        Ok(false)
    };
    let (has_acc, has_gyr, has_mag) = (group(1)?, group(4)?, group(7)?);
    let has_temp = seen[10];
    let mut rec = Recording::with_columns(has_acc, has_gyr, has_mag, has_temp);
    let expected = fields.len();
    let mut record = csv::StringRecord::new();
    loop {
        let more = reader
            .read_record(&mut record)
            .map_err(|e| malformed(&e, 0))?;
        if !more {
            break;
        }
        let line = record.position().map(|p| p.line()).unwrap_or(0);
        if record.len() == 1 && record.get(0) == Some("") {
            continue; // a blank line
        }
        if record.len() != expected {
            return Err(CsvError::FieldCount {
                line,
                found: record.len(),
                expected,
            });
        }
        let mut t = 0.0;
        let (mut a, mut g, mut m) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        let mut temp = 0.0;
        for (cell, &(f, column)) in record.iter().zip(fields.iter()) {
            let v = parse_cell(cell, line, column)?;
            match f {
                Field::T => t = v,
                Field::Acc(i) => a[i] = v,
                Field::Gyr(i) => g[i] = v,
                Field::Mag(i) => m[i] = v,
                Field::Temp => temp = v,
            }
        }
        if let Some(&last) = rec.t_s.last() {
            if t <= last {
                return Err(CsvError::TimeNotIncreasing { line, t_s: t });
            }
        }
        let s = Sample {
            t_s: t,
            acc: has_acc.then(|| Vector3::from(a)),
            gyr: has_gyr.then(|| Vector3::from(g)),
            mag: has_mag.then(|| Vector3::from(m)),
            temp_c: has_temp.then_some(temp),
        };
        rec.push(s)
            .map_err(|source| CsvError::Recording { line, source })?;
    }
    if rec.is_empty() {
        return Err(CsvError::NoSamples);
    }
    Ok(rec)
}

fn malformed(e: &csv::Error, default_line: u64) -> CsvError {
    let line = e.position().map(|p| p.line()).unwrap_or(default_line);
    let message = match e.kind() {
        csv::ErrorKind::Utf8 { .. } => "a value is not valid UTF-8 text".to_string(),
        _ => e.to_string(),
    };
    CsvError::Malformed { line, message }
}

fn parse_cell(cell: &str, line: u64, column: &'static str) -> Result<f64, CsvError> {
    let v: f64 = cell.parse().map_err(|_| CsvError::NotANumber {
        line,
        column,
        value: clip(cell),
    })?;
    if !v.is_finite() {
        return Err(CsvError::NotFinite {
            line,
            column,
            value: clip(cell),
        });
    }
    Ok(v)
}

/// A cell quoted in an error message, cut to a readable length.
fn clip(cell: &str) -> String {
    let mut s: String = cell.chars().take(40).collect();
    if cell.chars().count() > 40 {
        s.push_str("...");
    }
    s
}

/// A value with 10 significant digits, written as short as it can be (9.81, not 9.810000000e0).
pub fn format_value(v: f64) -> String {
    let rounded: f64 = format!("{v:.9e}").parse().unwrap_or(v);
    format!("{rounded}")
}

/// Writes a recording as canonical CSV: the header with the present sensors' columns, one line per sample.
/// Sensor values keep 10 significant digits; time keeps full precision so it stays strictly increasing.
pub fn write_csv(rec: &Recording) -> String {
    let mut header: Vec<&str> = vec!["t_s"];
    if rec.acc.is_some() {
        header.extend_from_slice(&COLUMNS[1..4]);
    }
    if rec.gyr.is_some() {
        header.extend_from_slice(&COLUMNS[4..7]);
    }
    if rec.mag.is_some() {
        header.extend_from_slice(&COLUMNS[7..10]);
    }
    if rec.temp_c.is_some() {
        header.push("temp_c");
    }
    let mut out = String::with_capacity(16 + rec.len() * header.len() * 14);
    out.push_str(&header.join(","));
    out.push('\n');
    let n = rec.len();
    let push_vec = |out: &mut String, col: &Option<Vec<Vector3<f64>>>, i: usize| {
        if let Some(c) = col {
            if let Some(v) = c.get(i) {
                for x in v.iter() {
                    out.push(',');
                    out.push_str(&format_value(*x));
                }
            }
        }
    };
    for i in 0..n {
        out.push_str(&format!("{}", rec.t_s[i]));
        push_vec(&mut out, &rec.acc, i);
        push_vec(&mut out, &rec.gyr, i);
        push_vec(&mut out, &rec.mag, i);
        if let Some(c) = &rec.temp_c {
            if let Some(v) = c.get(i) {
                out.push(',');
                out.push_str(&format_value(*v));
            }
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_rec() -> Recording {
        let mut r = Recording::with_columns(true, true, true, true);
        for i in 0..50 {
            let x = i as f64;
            r.push(Sample {
                t_s: x / 200.0,
                acc: Some(Vector3::new(0.123456789123 * x, -9.80665, 1e-7 * x)),
                gyr: Some(Vector3::new(0.01 * x.sin(), -0.002, 3.0)),
                mag: Some(Vector3::new(21.0 + x, -5.5, 48.123456789)),
                temp_c: Some(24.5 + 0.01 * x),
            })
            .unwrap();
        }
        r
    }

    #[test]
    fn round_trip_keeps_ten_digits() {
        let r = sample_rec();
        let text = write_csv(&r);
        assert!(
            text.starts_with("t_s,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z,mag_x,mag_y,mag_z,temp_c\n")
        );
        let back = read_csv(&text).unwrap();
        assert_eq!(back.len(), 50);
        assert_eq!(back.t_s, r.t_s, "time is written exactly");
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
        for (col_a, col_b) in [
            (&back.acc, &r.acc),
            (&back.gyr, &r.gyr),
            (&back.mag, &r.mag),
        ] {
            for (u, v) in col_a.as_ref().unwrap().iter().zip(col_b.as_ref().unwrap()) {
                for k in 0..3 {
                    assert!(rel(u[k], v[k]) <= 5e-10, "{} vs {}", u[k], v[k]);
                }
            }
        }
        assert_eq!(format_value(9.81), "9.81");
        assert_eq!(format_value(0.1234567890123), "0.123456789");
    }

    #[test]
    fn absent_sensors_leave_columns_out_and_order_is_free() {
        let text = "# a comment\nacc_z,t_s,acc_x,acc_y\n9.8,0.0,0.1,0.2\n9.7,0.01,0.1,0.2\n";
        let r = read_csv(text).unwrap();
        assert!(r.gyr.is_none() && r.mag.is_none() && r.temp_c.is_none());
        assert_eq!(r.acc.as_ref().unwrap()[1], Vector3::new(0.1, 0.2, 9.7));
        let out = write_csv(&r);
        assert!(
            out.starts_with("t_s,acc_x,acc_y,acc_z\n0,0.1,0.2,9.8\n"),
            "{out}"
        );
    }

    #[test]
    fn bad_rows_name_line_and_column() {
        let e = read_csv("t_s,acc_x,acc_y,acc_z\n0,1,2,3\n0.1,1,abc,3\n").unwrap_err();
        assert_eq!(
            e,
            CsvError::NotANumber {
                line: 3,
                column: "acc_y",
                value: "abc".into()
            }
        );
        assert!(e.to_string().contains("line 3, column acc_y"));
        let e = read_csv("t_s,gyr_x,gyr_y,gyr_z\n0,1,2,3\n0.1,NaN,2,3\n").unwrap_err();
        assert!(
            matches!(
                e,
                CsvError::NotFinite {
                    line: 3,
                    column: "gyr_x",
                    ..
                }
            ),
            "{e:?}"
        );
        let e = read_csv("t_s,mag_x,mag_y,mag_z\n0,1,2,3\n0.1,1,2\n").unwrap_err();
        assert_eq!(
            e,
            CsvError::FieldCount {
                line: 3,
                found: 3,
                expected: 4
            }
        );
        let e = read_csv("t_s,acc_x\n0,1\n").unwrap_err();
        assert!(e.to_string().contains("acc_x but not acc_y"), "{e}");
        let e = read_csv("t_s,acc_x,acc_y,acc_q\n").unwrap_err();
        assert_eq!(
            e,
            CsvError::UnknownColumn {
                column: 4,
                name: "acc_q".into()
            }
        );
        let e = read_csv("acc_x,acc_y,acc_z\n1,2,3\n").unwrap_err();
        assert_eq!(e, CsvError::MissingTime);
        let e = read_csv("t_s,t_s\n").unwrap_err();
        assert!(matches!(e, CsvError::DuplicateColumn { column: 2, .. }));
        let e = read_csv("t_s,temp_c\n0,20\n0,21\n").unwrap_err();
        assert_eq!(e, CsvError::TimeNotIncreasing { line: 3, t_s: 0.0 });
        let e = read_csv("t_s,temp_c\n0,inf\n").unwrap_err();
        assert!(matches!(
            e,
            CsvError::NotFinite {
                line: 2,
                column: "temp_c",
                ..
            }
        ));
    }

    #[test]
    fn empty_inputs_are_errors() {
        assert_eq!(read_csv(""), Err(CsvError::Empty));
        assert_eq!(read_csv("  \n\n"), Err(CsvError::Empty));
        assert_eq!(
            read_csv("t_s,acc_x,acc_y,acc_z\n"),
            Err(CsvError::NoSamples)
        );
        assert!(read_csv("\"unterminated,1\n").is_err());
    }
}
