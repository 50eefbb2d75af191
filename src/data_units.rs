//! The unit of the data's values, as its source states it (issue 18 item 7: an imucal annotated session's
//! raw counts were labelled m/s^2). Every source delivers SI (m/s^2, rad/s, uT: the recording's contract,
//! docs/recording-format.md) except an imucal annotated session, whose accelerometer and gyrometer columns
//! the importer keeps as the sensor's raw counts (`imu_core::io::import::imucal`: no scale factor is
//! stated in the file, so none is invented). A calibration solved on such data maps counts to SI
//! (the accelerometer against g, the gyrometer against the rotations between still poses): its T is in
//! counts per SI unit and its bias in counts; the values it corrects are SI. Plain data, tested natively.

use imu_core::calibration::SensorKind;

/// The unit of values whose scale nobody stated (the core's, `imu_core::io::provenance::RAW_COUNTS`, which
/// the CLI prints).
pub use imu_core::io::provenance::RAW_COUNTS;

/// The unit of `kind`'s raw values in data from `board`: the core's rule
/// (`imu_core::io::provenance::source_unit`), the one the CLI applies.
pub fn raw_unit(board: &str, kind: SensorKind) -> &'static str {
    imu_core::io::provenance::source_unit(board, kind)
}

/// Whether `kind`'s raw values from `board` are in the sensor's SI unit.
pub fn raw_is_si(board: &str, kind: SensorKind) -> bool {
    raw_unit(board, kind) == kind.unit()
}

/// The unit of `kind`'s values from `data_board` as shown: raw, or corrected by a calibration made on data
/// from `cal_board`. A calibration maps the unit of the data it was solved on to SI; applied to data in another
/// unit its output has no known unit.
pub fn corrected_unit(data_board: &str, kind: SensorKind, cal_board: Option<&str>) -> &'static str {
    let raw = raw_unit(data_board, kind);
    match cal_board {
        None => raw,
        Some(cb) if raw_unit(cb, kind) == raw => kind.unit(),
        Some(_) => "unit unknown (the calibration was solved on data in another unit)",
    }
}

/// The unit label of a plot that draws the calibrated values (when `cal_board` is given) over the raw ones.
pub fn plot_unit(data_board: &str, kind: SensorKind, cal_board: Option<&str>) -> &'static str {
    let raw = raw_unit(data_board, kind);
    let shown = corrected_unit(data_board, kind, cal_board);
    match (raw == shown, kind, raw == RAW_COUNTS) {
        (true, _, _) => shown,
        (false, SensorKind::Accelerometer, true) => {
            "m/s^2 calibrated; raw in raw counts (unit unknown)"
        }
        (false, SensorKind::Gyrometer, true) => {
            "rad/s calibrated; raw in raw counts (unit unknown)"
        }
        (false, _, _) => {
            "calibrated: unit unknown (the calibration was solved on data in another unit)"
        }
    }
}

/// What a calibration of `kind` solved on data from `board` is in, when that is not SI (the core's sentence,
/// `imu_core::calibration::measured_unit::units_note`, which the saved file's notes carry). `None` for SI data.
pub fn calibration_units_note(board: &str, kind: SensorKind) -> Option<String> {
    imu_core::calibration::measured_unit::units_note(board, kind)
}

/// A warning for tracking data from `board` (corrected by a calibration made on `cal_board`) whose
/// accelerometer or gyrometer is not in SI: the track treats them as m/s^2 and rad/s.
pub fn tracking_units_warning(board: &str, cal_board: Option<&str>) -> Option<String> {
    let acc = corrected_unit(board, SensorKind::Accelerometer, cal_board);
    let gyr = corrected_unit(board, SensorKind::Gyrometer, cal_board);
    (acc != "m/s^2" || gyr != "rad/s").then(|| {
        format!(
            "This data's accelerometer is in {acc} and its gyrometer in {gyr}, not m/s^2 and rad/s: the track below reads them as m/s^2 and rad/s, so its metres mean nothing. Calibrate the board on this data (Calibrate: the whole board) and apply that calibration."
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use imu_core::io::import::Format;

    const IMUCAL: &str = "imucal annotated session file";

    #[test]
    fn imucal_raw_counts_are_not_labelled_si() {
        assert_eq!(
            crate::provenance::file_source(Format::ImucalAnnotated, b"part,samples"),
            IMUCAL
        );
        assert_eq!(raw_unit(IMUCAL, SensorKind::Accelerometer), RAW_COUNTS);
        assert_eq!(raw_unit(IMUCAL, SensorKind::Gyrometer), RAW_COUNTS);
        assert!(!raw_is_si(IMUCAL, SensorKind::Gyrometer));
        for board in [
            "x-io NGIMU file",
            "imucal Ferraris session file",
            "simulated board (ideal sensors)",
        ] {
            assert_eq!(raw_unit(board, SensorKind::Accelerometer), "m/s^2");
            assert_eq!(raw_unit(board, SensorKind::Gyrometer), "rad/s");
        }
        // Calibrated on the counts themselves: SI out. Another board's calibration on counts: unknown.
        assert_eq!(
            corrected_unit(IMUCAL, SensorKind::Accelerometer, Some(IMUCAL)),
            "m/s^2"
        );
        assert!(
            corrected_unit(IMUCAL, SensorKind::Accelerometer, Some("x-io NGIMU file"))
                .starts_with("unit unknown")
        );
        assert!(
            corrected_unit("x-io NGIMU file", SensorKind::Gyrometer, Some(IMUCAL))
                .starts_with("unit unknown")
        );
        assert_eq!(
            plot_unit(IMUCAL, SensorKind::Accelerometer, None),
            RAW_COUNTS
        );
        assert!(plot_unit(IMUCAL, SensorKind::Accelerometer, Some(IMUCAL))
            .starts_with("m/s^2 calibrated; raw in raw counts"));
        assert_eq!(
            plot_unit(
                "x-io NGIMU file",
                SensorKind::Accelerometer,
                Some("x-io NGIMU file")
            ),
            "m/s^2"
        );
        let note = calibration_units_note(IMUCAL, SensorKind::Accelerometer).unwrap();
        assert!(
            note.contains("counts per m/s^2") && note.contains("bias in counts"),
            "{note}"
        );
        assert!(calibration_units_note("x-io NGIMU file", SensorKind::Accelerometer).is_none());
        assert!(tracking_units_warning(IMUCAL, None)
            .unwrap()
            .contains("raw counts (unit unknown)"));
        assert!(tracking_units_warning(IMUCAL, Some(IMUCAL)).is_none());
        assert!(tracking_units_warning("PyShoe trial file", None).is_none());
        // The page's rule is the core's (the CLI's): every source, every sensor.
        for board in [
            IMUCAL,
            "x-io NGIMU file",
            "imucal Ferraris session file",
            "simulated board (ideal sensors)",
            "TM4C123 + CJMCU-10DOF",
        ] {
            for kind in [
                SensorKind::Accelerometer,
                SensorKind::Gyrometer,
                SensorKind::Magnetometer,
            ] {
                assert_eq!(
                    raw_unit(board, kind),
                    imu_core::io::provenance::source_unit(board, kind)
                );
            }
        }
    }
}
