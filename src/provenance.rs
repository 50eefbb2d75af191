//! Which board data comes from, and whether the active calibration belongs to it (issue 18 item 2).
//!
//! A calibration corrects one board's sensors (thesis 4.3-4.4: T and b are properties of that MPU-9250 and
//! AK8963, not of a kind of board), so it is applied by default only to data from the board it was made on:
//! the same simulated board (same distortion), the same firmware board (its config frame: firmware version,
//! sensors, AK8963 ASA values), or a file that says it was recorded there (`# source:` line of an exported
//! recording). Another tool's file (x-io, PyShoe, imucal, ...) is its own source. The user may still apply
//! it; either way every result says "raw" or "calibrated with NAME (date)". Plain data, tested natively.

use imu_core::calibration::CalibrationSet;
use imu_core::io::gyro_stamp::GyroStamp;
use imu_core::io::import::Format;
use imu_core::io::provenance as core_provenance;
use imu_core::simulation::Distortions;
use imu_wire::config::Config;

use crate::source::Distortion;

/// The board name of a calibration made before boards were identified (the Calibrate screen's old default):
/// it names a kind of board, so it is taken to belong to any firmware board.
pub const GENERIC_BOARD: &str = core_provenance::FIRMWARE_BOARD;

/// The simulated board with `distortion`: ideal sensors and the thesis's sensor errors are two boards. The
/// name is the core's (`imu_core::io::provenance::simulated_board`), so the page, the CLI and exported files
/// name the board alike.
pub fn simulated_board(distortion: Distortion) -> String {
    let distortions = match distortion {
        Distortion::Thesis => Distortions::thesis(),
        Distortion::None => Distortions::none(),
    };
    core_provenance::simulated_board(&distortions)
}

/// Whether data from `board` has gyro samples that are mean rates over the interval before their time stamps:
/// the simulated board follows the thesis's Eq. 6.1 (gyr(k) = Omega(k) / dt); a real sensor reads the rate at its
/// sample instant. The lag estimate needs to know (`sensor_delay::GyroStamp`), or it reads half a sample off.
pub fn gyro_interval_mean(board: &str) -> bool {
    board.starts_with(core_provenance::SIMULATED_BOARD)
}

/// What a gyro sample of data from `board` stands for, as its source declares it
/// (`imu_core::io::provenance::source_gyro_stamp`): the simulated board's Eq. 6.1 interval means, the firmware
/// board's point samples (MPU-9250 output registers), an imported file's format's convention (x-io point
/// samples, PyShoe interval means); `None` for a source that does not say (the filter's fallback then).
pub fn gyro_stamp(board: &str) -> Option<GyroStamp> {
    core_provenance::source_gyro_stamp(board)
}

/// The gyro full scale data from `board` is known to read to, rad/s (`imu_core::io::provenance::
/// source_gyro_full_scale_rad_s`): the simulated board's, an imported file's format's; `None` where the
/// source does not say (the track's ceiling rule then decides).
pub fn gyro_full_scale_rad_s(board: &str) -> Option<f64> {
    core_provenance::source_gyro_full_scale_rad_s(board)
}

/// A firmware board as its config frame identifies it: firmware version, sensors that answered and the
/// AK8963's fuse-ROM sensitivity adjustments (ASA, different from chip to chip); named by the core
/// (`imu_core::io::provenance::firmware_board`).
pub fn serial_board(c: &Config) -> String {
    let sensors: Vec<&str> = c.sensor_names().collect();
    core_provenance::firmware_board(c.firmware_version, &sensors, c.asa)
}

/// A firmware board before its config frame arrived (starts with the core's `SERIAL_BOARD`, which declares
/// the firmware board's point samples).
pub const SERIAL_UNIDENTIFIED: &str = "board on Web Serial (not identified yet: no config frame)";

/// The source of an imported file: the board an imu-lab recording names in its `# source:` comment line,
/// else the tool whose format it is (`imu_core::io::provenance::imported_source`, as the CLI writes it).
pub fn file_source(format: Format, bytes: &[u8]) -> String {
    core_provenance::imported_source(format, bytes)
}

/// The `# source: ...` line among the comment lines that open a recording CSV, if any.
pub use core_provenance::stated_source;

/// Whether a calibration made on `cal_board` belongs to data from `data_board`.
pub fn same_board(cal_board: &str, data_board: &str) -> bool {
    let (c, d) = (cal_board.trim(), data_board.trim());
    !c.is_empty() && (c == d || (c == GENERIC_BOARD && d.starts_with(GENERIC_BOARD)))
}

/// The date a calibration was made (its newest sensor's date), "2026-12-20 23:40 UTC"; empty when unknown.
pub fn calibration_date(set: &CalibrationSet) -> String {
    [&set.magnetometer, &set.gyrometer, &set.accelerometer]
        .into_iter()
        .flatten()
        .map(|c| c.meta.date.trim().to_string())
        .filter(|d| !d.is_empty())
        .max()
        .map(|d| short_date(&d))
        .unwrap_or_default()
}

/// "2026-12-12T22:40:00.000Z" -> "2026-12-12 22:40 UTC"; anything else unchanged.
pub fn short_date(iso: &str) -> String {
    match (iso.get(..10), iso.get(11..16)) {
        (Some(d), Some(t)) if iso.ends_with('Z') => format!("{d} {t} UTC"),
        _ => iso.to_string(),
    }
}

/// What is done with the active calibration for some data, and the words that say it.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationUse {
    /// Whether the calibration is applied.
    pub apply: bool,
    /// "raw" or "calibrated with NAME (date)": shown beside every result.
    pub label: String,
    /// Why, one sentence (empty when nothing needs saying: raw data with no calibration selected).
    pub why: String,
    /// Whether the calibration belongs to the data's board (what the default is).
    pub belongs: bool,
}

/// The label of a calibration applied: "calibrated with NAME (date)".
pub fn calibrated_label(set: &CalibrationSet) -> String {
    let date = calibration_date(set);
    if date.is_empty() {
        format!("calibrated with {}", set.name)
    } else {
        format!("calibrated with {} ({date})", set.name)
    }
}

/// Decides for data from `data_board`: the active calibration `active` (if any) is applied when it belongs
/// to that board, unless the user chose otherwise (`choice`: `Some(true)` apply anyway, `Some(false)` raw).
pub fn decide(
    active: Option<&CalibrationSet>,
    data_board: &str,
    choice: Option<bool>,
) -> CalibrationUse {
    let Some(cal) = active else {
        return CalibrationUse {
            apply: false,
            label: "raw".into(),
            why: String::new(),
            belongs: false,
        };
    };
    let belongs = same_board(&cal.board, data_board);
    let apply = choice.unwrap_or(belongs);
    let board = if cal.board.trim().is_empty() {
        "no board named".to_string()
    } else {
        format!("board: {}", cal.board.trim())
    };
    let why = match (apply, belongs, choice.is_some()) {
        (true, true, _) => format!(
            "the active calibration \"{}\" was made on this board ({})",
            cal.name,
            data_board.trim()
        ),
        (true, false, _) => format!(
            "the active calibration \"{}\" ({board}) is applied because you ticked it on, although the data comes from {}",
            cal.name,
            data_board.trim()
        ),
        (false, false, _) => format!(
            "the active calibration \"{}\" was not applied: it was made on another board ({board}) and this data comes from {}; tick \"apply the calibration\" to apply it anyway",
            cal.name,
            data_board.trim()
        ),
        (false, true, _) => format!(
            "raw data: you unticked the active calibration \"{}\" (made on this board)",
            cal.name
        ),
    };
    CalibrationUse {
        apply,
        label: if apply {
            calibrated_label(cal)
        } else {
            "raw".into()
        },
        why,
        belongs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use imu_core::calibration::{CalibrationMeta, SensorCalibration, SensorKind, SensorModel};

    fn cal(board: &str) -> CalibrationSet {
        let meta = CalibrationMeta {
            date: "2026-12-20T21:05:00.000Z".into(),
            ..CalibrationMeta::default()
        };
        CalibrationSet {
            name: "desk".into(),
            board: board.into(),
            magnetometer: Some(SensorCalibration::new(
                SensorKind::Magnetometer,
                SensorModel::identity(),
                meta,
            )),
            ..Default::default()
        }
    }

    #[test]
    fn a_calibration_applies_by_default_only_to_its_own_board() {
        let sim = simulated_board(Distortion::Thesis);
        let c = cal(&sim);
        let same = decide(Some(&c), &sim, None);
        assert!(same.apply && same.belongs);
        assert_eq!(same.label, "calibrated with desk (2026-12-20 21:05 UTC)");
        // An x-io walk is another source: raw, and the sentence says why and how to apply it anyway.
        let xio = file_source(Format::XioNgimu, b"Time (s),Gyroscope X (deg/s)\n");
        assert_eq!(xio, "x-io NGIMU file");
        let other = decide(Some(&c), &xio, None);
        assert!(!other.apply && !other.belongs);
        assert_eq!(other.label, "raw");
        assert!(
            other.why.contains("was not applied") && other.why.contains("x-io NGIMU file"),
            "{}",
            other.why
        );
        // Ticked on: applied, and said so.
        let forced = decide(Some(&c), &xio, Some(true));
        assert!(forced.apply && forced.label.starts_with("calibrated with desk"));
        assert!(forced.why.contains("you ticked it on"), "{}", forced.why);
        // Unticked on its own board: raw.
        assert!(!decide(Some(&c), &sim, Some(false)).apply);
        // The ideal simulated board is not the distorted one.
        assert!(!decide(Some(&c), &simulated_board(Distortion::None), None).apply);
        // No calibration: raw, nothing to say.
        let none = decide(None, &sim, Some(true));
        assert!(!none.apply && none.label == "raw" && none.why.is_empty());
    }

    #[test]
    fn a_firmware_board_is_known_by_its_config_and_an_exported_file_by_its_source_line() {
        let c = Config {
            asa: [176, 177, 165],
            ..Config::default()
        };
        let b = serial_board(&c);
        assert_eq!(
            b,
            "TM4C123 + CJMCU-10DOF, firmware 0.1.0, MPU-9250+AK8963+BMP280, ASA 176/177/165"
        );
        let other = Config {
            asa: [170, 177, 165],
            ..c
        };
        assert!(!same_board(&b, &serial_board(&other)));
        // The old generic board name belongs to any firmware board, not to the simulated one.
        assert!(same_board(GENERIC_BOARD, &b));
        assert!(!same_board(
            GENERIC_BOARD,
            &simulated_board(Distortion::Thesis)
        ));
        assert!(!same_board("", ""));
        let csv = "\u{feff}# imu-lab recording\n# source: simulated board (ideal sensors)\n# rate: 200 Hz\nt_s,acc_x,acc_y,acc_z\n0,0,0,9.8\n";
        assert_eq!(
            file_source(Format::Canonical, csv.as_bytes()),
            "simulated board (ideal sensors)"
        );
        assert_eq!(
            file_source(Format::Canonical, b"t_s,acc_x,acc_y,acc_z\n0,0,0,9.8\n"),
            "imu-lab recording CSV file"
        );
        // A source line after the header is data, not provenance.
        assert_eq!(stated_source(b"t_s,acc_x\n# source: x\n"), None);
    }

    /// The page names every board as the core does (the CLI's `imported_source` and the `# source:` line of a
    /// converted file): one name per board, so a calibration made on the page belongs to the same board's
    /// data read by the CLI, and the other way round.
    #[test]
    fn the_pages_board_names_are_the_cores() {
        assert_eq!(
            simulated_board(Distortion::Thesis),
            core_provenance::SIMULATED_THESIS_BOARD
        );
        assert_eq!(
            simulated_board(Distortion::None),
            core_provenance::SIMULATED_IDEAL_BOARD
        );
        assert_eq!(
            simulated_board(Distortion::Thesis),
            core_provenance::simulated_board(&Distortions::thesis())
        );
        assert_eq!(
            simulated_board(Distortion::None),
            core_provenance::simulated_board(&Distortions::none())
        );
        // The firmware board: every combination of sensors that answered, two ASA triples.
        for sensors in 0..8u8 {
            for asa in [[176, 177, 165], [0, 255, 1]] {
                let c = Config {
                    firmware_version: [1, 2, 3],
                    sensors,
                    asa,
                    ..Config::default()
                };
                let mut names = Vec::new();
                if sensors & imu_wire::config::SENSOR_MPU9250 != 0 {
                    names.push("MPU-9250");
                }
                if sensors & imu_wire::config::SENSOR_AK8963 != 0 {
                    names.push("AK8963");
                }
                if sensors & imu_wire::config::SENSOR_BMP280 != 0 {
                    names.push("BMP280");
                }
                assert_eq!(
                    serial_board(&c),
                    core_provenance::firmware_board([1, 2, 3], &names, asa)
                );
            }
        }
        assert!(SERIAL_UNIDENTIFIED.starts_with(core_provenance::SERIAL_BOARD));
        assert_eq!(GENERIC_BOARD, core_provenance::FIRMWARE_BOARD);
        // Every imported format, with and without a source line.
        let csv = b"# source: x-io NGIMU file\nt_s,gyr_x\n0,0\n";
        for format in [
            Format::ImucalAnnotated,
            Format::ImucalFerraris,
            Format::XioCalInertialAndMag,
            Format::XioNgimu,
            Format::PyShoe,
            Format::MotionCal,
            Format::Canonical,
        ] {
            for bytes in [&b"t_s,gyr_x\n0,0\n"[..], &csv[..]] {
                assert_eq!(
                    file_source(format, bytes),
                    core_provenance::imported_source(format, bytes),
                    "{format:?}"
                );
            }
            assert_eq!(
                file_source(format, b""),
                core_provenance::file_source(format)
            );
        }
        assert_eq!(file_source(Format::Canonical, csv), "x-io NGIMU file");
    }

    /// Every board name the page gives data declares the gyro convention of its source: the simulated
    /// board Eq. 6.1 interval means, the firmware board (identified or not yet) point samples, an imported
    /// file its format's, an imu-lab CSV its source line's; nothing known, nothing declared.
    #[test]
    fn every_board_the_page_names_declares_its_gyro_convention() {
        for d in [Distortion::Thesis, Distortion::None] {
            let b = simulated_board(d);
            assert_eq!(gyro_stamp(&b), Some(GyroStamp::IntervalMean), "{b}");
            assert!(gyro_interval_mean(&b));
        }
        let fw = serial_board(&Config::default());
        assert_eq!(gyro_stamp(&fw), Some(GyroStamp::Instant), "{fw}");
        assert_eq!(gyro_stamp(SERIAL_UNIDENTIFIED), Some(GyroStamp::Instant));
        assert!(!gyro_interval_mean(&fw));
        let walk = b"Time (s),Gyroscope X (deg/s)\n";
        for (format, stamp) in [
            (Format::XioNgimu, Some(GyroStamp::Instant)),
            (Format::XioCalInertialAndMag, Some(GyroStamp::Instant)),
            (Format::PyShoe, Some(GyroStamp::IntervalMean)),
            (Format::ImucalAnnotated, None),
            (Format::MotionCal, None),
            (Format::Canonical, None),
        ] {
            let b = file_source(format, walk);
            assert_eq!(gyro_stamp(&b), stamp, "{b}");
            assert_eq!(
                gyro_stamp(&b),
                format.gyro_stamp().filter(|_| format != Format::Canonical)
            );
        }
        // An exported simulated-board recording is the simulated board's, though its format says points.
        let csv = b"# source: simulated board (ideal sensors)\nt_s,gyr_x\n0,0\n";
        let b = file_source(Format::Canonical, csv);
        assert_eq!(gyro_stamp(&b), Some(GyroStamp::IntervalMean));
        assert_eq!(Format::Canonical.gyro_stamp(), Some(GyroStamp::Instant));
    }
}
