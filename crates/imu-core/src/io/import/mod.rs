//! Importers: other tools' recordings read into imu-lab's SI [`Recording`], each with the unit conversion it
//! needs (1 g = 9.80665 m/s^2, deg/s -> rad/s, gauss -> 100 uT). One module per format; [`import_any`]
//! recognises the format from the file's first line (and, for imu_tk, its name).
//!
//! Every importer is total: garbage bytes, empty files, short rows or non-UTF-8 text give an [`ImportError`]
//! whose message says what is wrong and what to do, never a panic.

pub mod imu_tk;
pub mod imucal;
pub mod motioncal;
pub mod pyshoe;
pub mod xio;

use crate::io::gyro_stamp::GyroStamp;
use crate::io::recording::{Recording, RecordingError, Sample};
use crate::io::recording_csv::{self, CsvError};
use crate::io::truth::GroundTruth;
use thiserror::Error;

/// Standard gravity, m/s^2 per g (the conversion every importer of g units uses).
pub const G0_MPS2: f64 = 9.80665;
/// rad/s per deg/s.
pub const DEG_TO_RAD: f64 = std::f64::consts::PI / 180.0;
/// uT per gauss.
pub const GAUSS_TO_UT: f64 = 100.0;

/// The file formats imu-lab reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// imu-lab's own recording CSV (docs/recording-format.md).
    Canonical,
    /// imucal annotated session: `part,samples,acc_*,gyr_*` in raw counts.
    ImucalAnnotated,
    /// imucal's Ferraris example session: `n_samples,gyr_* (deg/s),acc_* (m/s^2)`.
    ImucalFerraris,
    /// x-io Gait-Tracking `..._CalInertialAndMag.csv`: packet number, deg/s, g, gauss at 256 Hz.
    XioCalInertialAndMag,
    /// x-io NGIMU export: `Time (s)`, deg/s, g.
    XioNgimu,
    /// PyShoe (University of Toronto) Vicon trial CSV: s, m/s^2, rad/s, Vicon position, zero-velocity labels.
    PyShoe,
    /// imu_tk ASCII file: `t x y z`, one sensor per file.
    ImuTk(imu_tk::ImuTkSensor),
    /// PJRC MotionCal serial log: `Raw:ax,ay,az,gx,gy,gz,mx,my,mz` integer lines.
    MotionCal,
}

impl Format {
    /// A short human name for messages and the UI.
    pub fn name(self) -> &'static str {
        match self {
            Format::Canonical => "imu-lab recording CSV",
            Format::ImucalAnnotated => "imucal annotated session",
            Format::ImucalFerraris => "imucal Ferraris session",
            Format::XioCalInertialAndMag => "x-io CalInertialAndMag",
            Format::XioNgimu => "x-io NGIMU",
            Format::PyShoe => "PyShoe trial",
            Format::ImuTk(_) => "imu_tk four-column",
            Format::MotionCal => "MotionCal Raw: log",
        }
    }
}

impl Format {
    /// What a gyro sample of this format stands for (the attitude step of `navigation::zupt_eskf` and the
    /// lag estimate of `calibration::sensor_delay` read it so), with the physical reason; `None` where the
    /// format is a generic logger of whatever sensor (imucal, imu_tk, MotionCal: calibration sessions),
    /// which `TrackOptions::gyro_stamp`'s fallback (the interval mean) then covers.
    pub fn gyro_stamp(self) -> Option<GyroStamp> {
        self.gyro_stamp_reason().map(|(s, _)| s)
    }

    /// The gyro's full scale this format's sensor is known to read to, rad/s (`navigation::gyro_saturation`
    /// then takes a ceiling only near it); `None` where the format does not fix its sensor or range (imu-lab's
    /// own CSV says it by its `# source:` line: `io::provenance::declared_gyro_full_scale_rad_s`; PyShoe's
    /// IMU was bought in several ranges; the calibration loggers carry whatever sensor).
    pub fn gyro_full_scale_rad_s(self) -> Option<f64> {
        match self {
            // x-io's NGIMU and x-IMU: +-2000 deg/s.
            Format::XioNgimu | Format::XioCalInertialAndMag => Some(2000f64.to_radians()),
            _ => None,
        }
    }

    /// `gyro_stamp` and its one-line reason.
    pub fn gyro_stamp_reason(self) -> Option<(GyroStamp, &'static str)> {
        match self {
            Format::Canonical => Some((
                GyroStamp::Instant,
                "the imu-lab board's MPU-9250 writes to its FIFO, at each tick of the output rate, the value of \
                 its digital low-pass filter at that tick (a point sample of the filtered rate; the filter's \
                 delay is a lag, not an average over the output interval)",
            )),
            Format::XioNgimu | Format::XioCalInertialAndMag => Some((
                GyroStamp::Instant,
                "x-io's IMUs read their MEMS gyroscope's output register at each sample and send that reading \
                 (a point sample of the sensor's low-passed rate), not a mean over the interval",
            )),
            Format::PyShoe => Some((
                GyroStamp::IntervalMean,
                "the PyShoe trials' industrial IMU oversamples its sensors and outputs at 200 Hz the \
                 moving average (boxcar) of the internal samples since the previous output, i.e. the mean \
                 over the interval ending at t_k",
            )),
            Format::ImucalAnnotated
            | Format::ImucalFerraris
            | Format::ImuTk(_)
            | Format::MotionCal => None,
        }
    }
}

/// A recording read from another tool's file, with what the importer did to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// SI units, except where `notes` says otherwise (imucal annotated sessions keep raw counts).
    pub recording: Recording,
    pub format: Format,
    /// Sentences on conversions and repairs (dropped duplicate rows, assumed sample rate, raw units).
    pub notes: Vec<String>,
    /// Ground truth the file carries, one position per sample (PyShoe's Vicon track), if any.
    pub truth: Option<GroundTruth>,
}

/// Why a file could not be imported, said so the user knows what to do.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ImportError {
    #[error("the file is empty: choose a file that holds a recording")]
    Empty,
    #[error("the file is not UTF-8 text (byte {offset} is invalid): export the recording as a text CSV file")]
    NotText { offset: usize },
    #[error("cannot tell which format this file is (it starts with '{start}'): imu-lab reads its own CSV (t_s,acc_x,...), imucal, x-io, PyShoe, imu_tk four-column and MotionCal Raw: files")]
    UnknownFormat { start: String },
    #[error("this is not a {format} file: its header should start with '{expected}' but starts with '{found}'")]
    Header {
        format: &'static str,
        expected: String,
        found: String,
    },
    #[error("{format}, line {line}: {found} values where {expected} are needed; the file may be cut short or not in this format")]
    FieldCount {
        format: &'static str,
        line: u64,
        found: usize,
        expected: usize,
    },
    #[error("{format}, line {line}, column {column}: '{value}' is not a number; repair or remove that line")]
    NotANumber {
        format: &'static str,
        line: u64,
        column: String,
        value: String,
    },
    #[error("{format}, line {line}, column {column}: '{value}' is not a finite number; repair or remove that line")]
    NotFinite {
        format: &'static str,
        line: u64,
        column: String,
        value: String,
    },
    #[error("{format}, line {line}: the CSV is malformed ({message}); check the quoting and the separators")]
    Malformed {
        format: &'static str,
        line: u64,
        message: String,
    },
    #[error("{format}, line {line}: time {t_s} s is earlier than the line before; the rows must be in time order")]
    TimeBackwards {
        format: &'static str,
        line: u64,
        t_s: f64,
    },
    #[error("the {format} file has a header but no samples: choose a file that holds data")]
    NoSamples { format: &'static str },
    #[error("the imucal section list is not usable: {0}")]
    SectionList(String),
    #[error("{0}")]
    Invalid(String),
    #[error("the recording CSV is not valid: {0}")]
    Csv(#[from] CsvError),
    #[error("{format}: {source}")]
    Recording {
        format: &'static str,
        source: RecordingError,
    },
}

/// Bytes as text, or the offset of the first invalid byte.
pub fn as_text(bytes: &[u8]) -> Result<&str, ImportError> {
    let text = std::str::from_utf8(bytes).map_err(|e| ImportError::NotText {
        offset: e.valid_up_to(),
    })?;
    Ok(text.strip_prefix('\u{feff}').unwrap_or(text))
}

/// The first non-empty, non-comment line, trimmed.
pub(crate) fn first_line(text: &str) -> &str {
    text.lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .unwrap_or("")
}

/// A line cut to a readable length for messages.
pub(crate) fn clip(s: &str, n: usize) -> String {
    let mut out: String = s.chars().take(n).collect();
    if s.chars().count() > n {
        out.push_str("...");
    }
    out
}

/// Reads any supported file. `file_name` is only used to tell imu_tk files apart (acc/gyr/mag in the name).
pub fn import_any(file_name: &str, bytes: &[u8]) -> Result<Imported, ImportError> {
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(ImportError::Empty);
    }
    let text = as_text(bytes)?;
    let line = first_line(text);
    let lower = line.to_ascii_lowercase();
    // PyShoe's header also has a t_s column: test it first. Any other header with t_s is the canonical CSV,
    // whose reader names a misspelt column precisely.
    let cells: Vec<&str> = lower.split(',').map(str::trim).collect();
    if cells.contains(&"t_s") && !pyshoe::looks_like(line) {
        let recording = recording_csv::read_csv(text)?;
        return Ok(Imported {
            recording,
            format: Format::Canonical,
            notes: Vec::new(),
            truth: None,
        });
    }
    if pyshoe::looks_like(line) {
        let trial = pyshoe::read(text)?;
        return Ok(Imported {
            recording: trial.recording,
            format: Format::PyShoe,
            notes: vec![format!(
                "PyShoe trial: {} Vicon positions kept as ground truth (the Position screen scores the track as PyShoe does); body z points down",
                trial.vicon_m.len()
            )],
            truth: Some(GroundTruth::pyshoe(&trial.vicon_m)),
        });
    }
    if xio::looks_like_cal_inertial_and_mag(line) {
        let r = xio::read_cal_inertial_and_mag(text)?;
        return Ok(Imported {
            recording: r.recording,
            format: Format::XioCalInertialAndMag,
            notes: r.notes,
            truth: None,
        });
    }
    if xio::looks_like_ngimu(line) {
        let r = xio::read_ngimu(text)?;
        return Ok(Imported {
            recording: r.recording,
            format: Format::XioNgimu,
            notes: r.notes,
            truth: None,
        });
    }
    if imucal::looks_like_annotated(line) {
        let s = imucal::read_annotated(text)?;
        let names: Vec<&str> = s.parts.iter().map(|(n, _)| n.as_str()).collect();
        return Ok(Imported {
            recording: s.recording,
            format: Format::ImucalAnnotated,
            notes: vec![
                format!(
                    "imucal annotated session: acc and gyr columns hold RAW COUNTS (not SI), t = sample / {} Hz",
                    imucal::ANNOTATED_RATE_HZ
                ),
                format!("parts: {}", names.join(", ")),
            ],
            truth: None,
        });
    }
    if imucal::looks_like_ferraris(line) {
        let s = imucal::read_ferraris(text, None)?;
        return Ok(Imported {
            recording: s.recording,
            format: Format::ImucalFerraris,
            notes: vec![format!(
                "imucal Ferraris session: deg/s -> rad/s, t = sample / {} Hz; load the section list with import::imucal::read_ferraris",
                imucal::FERRARIS_RATE_HZ
            )],
            truth: None,
        });
    }
    if motioncal::looks_like(text) {
        let r = motioncal::read(text)?;
        return Ok(Imported {
            recording: r.recording,
            format: Format::MotionCal,
            notes: r.notes,
            truth: None,
        });
    }
    if imu_tk::looks_like(line) {
        let sensor = imu_tk::ImuTkSensor::from_file_name(file_name).ok_or_else(|| {
            ImportError::Invalid(format!(
                "'{}' looks like an imu_tk four-column file (t x y z) but its name does not say which sensor it holds: put acc, gyr or mag in the file name",
                clip(file_name, 60)
            ))
        })?;
        let opts = imu_tk::ImuTkOptions::si(sensor);
        let r = imu_tk::read(text, &opts)?;
        return Ok(Imported {
            recording: r.recording,
            format: Format::ImuTk(sensor),
            notes: r.notes,
            truth: None,
        });
    }
    Err(ImportError::UnknownFormat {
        start: clip(line, 60),
    })
}

/// A CSV table reader shared by the importers: header checked, each cell parsed as a finite number with an
/// error naming the format, line and column.
pub(crate) struct Table<'a> {
    pub format: &'static str,
    pub header: Vec<String>,
    reader: csv::Reader<&'a [u8]>,
    record: csv::StringRecord,
}

impl<'a> Table<'a> {
    /// Opens `text` and checks that its header starts with `expected` (case-insensitive, trimmed).
    pub fn open(
        format: &'static str,
        text: &'a str,
        expected: &[&str],
    ) -> Result<Self, ImportError> {
        if text.trim().is_empty() {
            return Err(ImportError::Empty);
        }
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| ImportError::Malformed {
                format,
                line: 1,
                message: e.to_string(),
            })?
            .iter()
            .map(str::to_string)
            .collect();
        let ok = header.len() >= expected.len()
            && expected
                .iter()
                .zip(&header)
                .all(|(e, h)| e.eq_ignore_ascii_case(h));
        if !ok {
            return Err(ImportError::Header {
                format,
                expected: clip(&expected.join(","), 80),
                found: clip(&header.join(","), 80),
            });
        }
        Ok(Table {
            format,
            header,
            reader,
            record: csv::StringRecord::new(),
        })
    }

    /// The next non-blank row with at least `need` cells, as (line number, cells); `None` at the end.
    pub fn next_row(
        &mut self,
        need: usize,
    ) -> Result<Option<(u64, &csv::StringRecord)>, ImportError> {
        loop {
            let more =
                self.reader
                    .read_record(&mut self.record)
                    .map_err(|e| ImportError::Malformed {
                        format: self.format,
                        line: e.position().map(|p| p.line()).unwrap_or(0),
                        message: match e.kind() {
                            csv::ErrorKind::Utf8 { .. } => "a value is not UTF-8 text".into(),
                            _ => e.to_string(),
                        },
                    })?;
            if !more {
                return Ok(None);
            }
            let line = self.record.position().map(|p| p.line()).unwrap_or(0);
            if self.record.iter().all(str::is_empty) {
                continue;
            }
            if self.record.len() < need {
                return Err(ImportError::FieldCount {
                    format: self.format,
                    line,
                    found: self.record.len(),
                    expected: need,
                });
            }
            return Ok(Some((line, &self.record)));
        }
    }
}

/// Whether a row at `t_s` extends `recording`: `Ok(true)` to push it, `Ok(false)` for a repeated timestamp
/// (the first row is kept), and an error naming the line when time goes backwards.
pub(crate) fn time_advances(
    format: &'static str,
    line: u64,
    recording: &Recording,
    t_s: f64,
) -> Result<bool, ImportError> {
    match recording.t_s.last() {
        Some(&last) if t_s < last => Err(ImportError::TimeBackwards { format, line, t_s }),
        Some(&last) if t_s == last => Ok(false),
        _ => Ok(true),
    }
}

/// Appends `sample` to `recording`, naming the format in the error.
pub(crate) fn push_sample(
    format: &'static str,
    recording: &mut Recording,
    sample: Sample,
) -> Result<(), ImportError> {
    recording
        .push(sample)
        .map_err(|source| ImportError::Recording { format, source })
}

/// Parses one cell as a finite number, or says which line and column is wrong.
pub(crate) fn number(
    format: &'static str,
    line: u64,
    column: &str,
    cell: &str,
) -> Result<f64, ImportError> {
    let v: f64 = cell.trim().parse().map_err(|_| ImportError::NotANumber {
        format,
        line,
        column: column.to_string(),
        value: clip(cell, 40),
    })?;
    if !v.is_finite() {
        return Err(ImportError::NotFinite {
            format,
            line,
            column: column.to_string(),
            value: clip(cell, 40),
        });
    }
    Ok(v)
}

/// Reads cells `first..first+3` as a vector.
pub(crate) fn vec3(
    format: &'static str,
    line: u64,
    header: &[String],
    row: &csv::StringRecord,
    first: usize,
) -> Result<nalgebra::Vector3<f64>, ImportError> {
    let mut v = [0.0; 3];
    for (k, slot) in v.iter_mut().enumerate() {
        let i = first + k;
        let name = header.get(i).map(String::as_str).unwrap_or("?");
        *slot = number(format, line, name, row.get(i).unwrap_or(""))?;
    }
    Ok(nalgebra::Vector3::from(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn garbage_never_panics() {
        use rand::{rngs::StdRng, Rng, SeedableRng};
        let mut rng = StdRng::seed_from_u64(7);
        let seeds: [&[u8]; 6] = [
            b"t_s,acc_x,acc_y,acc_z\n",
            b"Packet number,Gyroscope X (deg/s)\n",
            b"Time (s),Gyroscope X (deg/s)\n",
            b"part,samples,acc_x\n",
            b"Raw:",
            b"0.1 1 2 3\n",
        ];
        for i in 0..600 {
            let mut bytes: Vec<u8> = seeds[i % seeds.len()].to_vec();
            let n = rng.random_range(0..200);
            for _ in 0..n {
                // Mostly printable CSV-ish bytes, sometimes anything.
                let b: u8 = if rng.random_bool(0.8) {
                    b"0123456789.,-e \n:Raw"[rng.random_range(0..20)]
                } else {
                    rng.random()
                };
                bytes.push(b);
            }
            let name = ["x.csv", "acc.txt", "gyr.txt", "mag.txt"][i % 4];
            match import_any(name, &bytes) {
                Ok(imp) => {
                    assert!(!imp.recording.is_empty());
                    imp.recording.validate().unwrap();
                }
                Err(e) => assert!(!e.to_string().is_empty()),
            }
        }
    }

    #[test]
    fn empty_unknown_and_binary() {
        assert_eq!(import_any("a.csv", b""), Err(ImportError::Empty));
        assert_eq!(import_any("a.csv", b" \n\t"), Err(ImportError::Empty));
        assert!(matches!(
            import_any("a.csv", b"hello,world\n1,2\n"),
            Err(ImportError::UnknownFormat { .. })
        ));
        assert_eq!(
            import_any("a.csv", b"t_s,acc_x\xff\n"),
            Err(ImportError::NotText { offset: 9 })
        );
        let e = import_any("data.txt", b"0.0 1 2 3\n0.1 1 2 3\n").unwrap_err();
        assert!(e.to_string().contains("acc, gyr or mag"), "{e}");
    }

    #[test]
    fn imu_tk_and_motioncal_are_recognised() {
        let imp = import_any(
            "logs/xsens_acc.txt",
            b"0.00 0.1 0.2 9.8\n0.01 0.1 0.2 9.8\n",
        )
        .unwrap();
        assert_eq!(
            imp.format,
            Format::ImuTk(imu_tk::ImuTkSensor::Accelerometer)
        );
        assert_eq!(imp.recording.acc.as_ref().unwrap()[1].z, 9.8);
        let imp = import_any("gyro.csv", b"0,1,2,3\n0.5,1,2,3\n").unwrap();
        assert_eq!(imp.format, Format::ImuTk(imu_tk::ImuTkSensor::Gyrometer));
        let imp = import_any(
            "cal.log",
            b"boot\nRaw:0,0,8192,0,0,0,100,0,-400\nRaw:0,0,8192,0,0,0,100,0,-400\n",
        )
        .unwrap();
        assert_eq!(imp.format, Format::MotionCal);
        assert_eq!(
            imp.recording.mag.as_ref().unwrap()[0],
            nalgebra::Vector3::new(10.0, 0.0, -40.0)
        );
        assert_eq!(imp.recording.acc.as_ref().unwrap()[0].z, G0_MPS2);
    }

    #[test]
    fn canonical_csv_is_recognised() {
        let imp = import_any("r.csv", b"t_s,gyr_x,gyr_y,gyr_z\n0,1,2,3\n0.5,1,2,3\n").unwrap();
        assert_eq!(imp.format, Format::Canonical);
        assert_eq!(imp.recording.len(), 2);
        let imp = import_any("r.csv", b"gyr_x,gyr_y,gyr_z,t_s\n1,2,3,0\n").unwrap();
        assert_eq!(imp.format, Format::Canonical);
        let e = import_any("r.csv", b"t_s,gyro_x,gyro_y,gyro_z\n0,1,2,3\n").unwrap_err();
        assert!(
            e.to_string().contains("'gyro_x' is not a recording column"),
            "{e}"
        );
    }
}
