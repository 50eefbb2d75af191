//! Where a recording came from, as its file says, and what that source declares about its gyro samples
//! (`io::gyro_stamp::GyroStamp`).
//!
//! Another tool's file (x-io, PyShoe, imucal, ...) is its own source, and its format declares the convention
//! (`Format::gyro_stamp`). imu-lab's own recording CSV carries recordings of several sources (the simulated
//! board, the firmware board, or another tool's file re-exported), so its convention is the one of the source
//! its `# source:` comment line names (docs/recording-format.md), not the format's: the simulated board follows
//! the thesis's Eq. 6.1 (gyr(k) = Omega(k) / dt, an interval mean), the firmware board reads its MPU-9250's
//! output registers (point samples of the low-passed rate). A file that names no source declares nothing
//! (`None`: `TrackOptions::gyro_stamp`'s fallback, the interval mean). Plain text in, no panic on any bytes.

use crate::calibration::SensorKind;
use crate::io::gyro_stamp::GyroStamp;
use crate::io::import::imu_tk::ImuTkSensor;
use crate::io::import::Format;
use crate::simulation::Distortions;

/// How the simulated board's names start ("simulated board (thesis's sensor errors, 6.3)", "simulated board
/// (ideal sensors)"): the thesis's simulation, whose gyro samples are Eq. 6.1 interval means.
pub const SIMULATED_BOARD: &str = "simulated board";

/// How the firmware board's names start (the TM4C123 with the CJMCU-10DOF: MPU-9250, AK8963, BMP280), before
/// its firmware version, sensors and AK8963 ASA values; also the name of a calibration made before boards
/// were identified.
pub const FIRMWARE_BOARD: &str = "TM4C123 + CJMCU-10DOF";

/// How the name of the firmware board on Web Serial starts before its config frame arrived.
pub const SERIAL_BOARD: &str = "board on Web Serial";

/// The simulated board with the thesis's sensor errors (6.3.1-6.3.3, `Distortions::thesis`).
pub const SIMULATED_THESIS_BOARD: &str = "simulated board (thesis's sensor errors, 6.3)";

/// The simulated board with ideal sensors (`Distortions::none`).
pub const SIMULATED_IDEAL_BOARD: &str = "simulated board (ideal sensors)";

/// The name of the simulated board whose sensors have `distortions` (measured = T . true + bias): the
/// thesis's and none are the page's two boards (a calibration belongs to one of them); any other set of
/// distortions is a board of its own. Every name starts with `SIMULATED_BOARD`.
pub fn simulated_board(distortions: &Distortions) -> String {
    if *distortions == Distortions::thesis() {
        SIMULATED_THESIS_BOARD.into()
    } else if *distortions == Distortions::none() {
        SIMULATED_IDEAL_BOARD.into()
    } else {
        format!("{SIMULATED_BOARD} (own sensor errors, not the thesis's)")
    }
}

/// The firmware board as its config frame identifies it: firmware version (major, minor, patch), the
/// sensors that answered ("MPU-9250", "AK8963", "BMP280") and the AK8963's fuse-ROM sensitivity adjustments
/// (ASA, different from chip to chip): "TM4C123 + CJMCU-10DOF, firmware 0.1.0, MPU-9250+AK8963+BMP280, ASA
/// 176/177/165".
pub fn firmware_board(firmware_version: [u8; 3], sensors: &[&str], asa: [u8; 3]) -> String {
    let [ma, mi, pa] = firmware_version;
    format!(
        "{FIRMWARE_BOARD}, firmware {ma}.{mi}.{pa}, {}, ASA {}/{}/{}",
        sensors.join("+"),
        asa[0],
        asa[1],
        asa[2]
    )
}

/// The formats whose files are their own source (all but imu-lab's own CSV).
const TOOL_FORMATS: [Format; 9] = [
    Format::ImucalAnnotated,
    Format::ImucalFerraris,
    Format::XioCalInertialAndMag,
    Format::XioNgimu,
    Format::PyShoe,
    Format::ImuTk(ImuTkSensor::Accelerometer),
    Format::ImuTk(ImuTkSensor::Gyrometer),
    Format::ImuTk(ImuTkSensor::Magnetometer),
    Format::MotionCal,
];

/// The source name of a file of `format` that says nothing more: "x-io NGIMU file".
pub fn file_source(format: Format) -> String {
    format!("{} file", format.name())
}

/// The source of a recording read from a file of `format` with contents `bytes`: the source an imu-lab
/// recording CSV names in its `# source:` line, else the tool whose format it is (`file_source`). Written
/// back as the `# source:` line of a re-exported or converted recording, so the copy declares what the
/// original did (`declared_gyro_stamp`).
pub fn imported_source(format: Format, bytes: &[u8]) -> String {
    if format == Format::Canonical {
        if let Some(s) = stated_source(bytes) {
            return s;
        }
    }
    file_source(format)
}

/// The unit of values whose scale nobody stated (the page's `data_units::RAW_COUNTS`).
pub const RAW_COUNTS: &str = "raw counts (unit unknown)";

/// The unit of `kind`'s values in data from `source` (a board name or a `file_source` name): the sensor's SI
/// unit (the recording's contract, docs/recording-format.md), except an imucal annotated session's
/// accelerometer and gyrometer, which its importer keeps as the sensor's raw counts (no scale factor is stated
/// in the file, so none is invented): `RAW_COUNTS`. A calibration solved on such data has T in counts per SI
/// unit and its bias in counts (the calibration file's `measured_unit`).
pub fn source_unit(source: &str, kind: SensorKind) -> &'static str {
    if source.trim() == file_source(Format::ImucalAnnotated) && kind != SensorKind::Magnetometer {
        RAW_COUNTS
    } else {
        kind.unit()
    }
}

/// The `# source: ...` line among the comment lines that open a recording CSV (in its first 4096 bytes), if
/// any.
pub fn stated_source(bytes: &[u8]) -> Option<String> {
    let b = &bytes[..bytes.len().min(4096)];
    let text = std::str::from_utf8(b).ok().or_else(|| {
        // A cut through a multi-byte character: read up to the last whole one.
        (1..4).find_map(|k| std::str::from_utf8(&b[..b.len().saturating_sub(k)]).ok())
    })?;
    text.trim_start_matches('\u{feff}')
        .lines()
        .take_while(|l| l.trim_start().starts_with('#') || l.trim().is_empty())
        .find_map(|l| {
            let l = l.trim_start().trim_start_matches('#').trim();
            l.strip_prefix("source:").map(|s| s.trim().to_string())
        })
        .filter(|s| !s.is_empty())
}

/// The tool format whose files are named `source` (`file_source`), if any.
fn tool_format(source: &str) -> Option<Format> {
    TOOL_FORMATS.into_iter().find(|f| source == file_source(*f))
}

/// What a file of `format` with contents `bytes` declares: `by_format` of its format, except for imu-lab's
/// own CSV, whose `# source:` line names its source (`by_source` of it; no line: `None`).
fn declared<T>(
    format: Format,
    bytes: &[u8],
    by_source: impl Fn(&str) -> Option<T>,
    by_format: impl Fn(Format) -> Option<T>,
) -> Option<T> {
    match format {
        Format::Canonical => stated_source(bytes).and_then(|s| by_source(&s)),
        other => by_format(other),
    }
}

/// The gyro sample convention of data from `source` (a board name or a `file_source` name), with the
/// physical reason; `None` when the source is unknown or declares nothing.
pub fn source_gyro_stamp_reason(source: &str) -> Option<(GyroStamp, &'static str)> {
    let s = source.trim();
    if s.starts_with(SIMULATED_BOARD) {
        return Some((
            GyroStamp::IntervalMean,
            "the simulated board follows the thesis's Eq. 6.1 (gyr(k) = Omega(k) / dt): each gyro sample is \
             the mean rate over the interval ending at its time stamp",
        ));
    }
    if s.starts_with(FIRMWARE_BOARD) || s.starts_with(SERIAL_BOARD) {
        return Some((
            GyroStamp::Instant,
            "the firmware board reads its MPU-9250's output registers at each sample: the value of its \
             digital low-pass filter at that tick (a point sample of the filtered rate; the filter's delay \
             is a lag, not an average over the interval)",
        ));
    }
    tool_format(s).and_then(Format::gyro_stamp_reason)
}

/// `source_gyro_stamp_reason` without the reason.
pub fn source_gyro_stamp(source: &str) -> Option<GyroStamp> {
    source_gyro_stamp_reason(source).map(|(s, _)| s)
}

/// The gyro full scale data from `source` is known to read to, rad/s: the simulated board models its
/// MPU-9250 at the widest range (+-2000 deg/s) and never clips; a firmware board's range is in its config
/// frame, not its name, so `None` (unknown: `navigation::gyro_saturation`'s ceiling rule decides); an
/// imported file by its format (`Format::gyro_full_scale_rad_s`).
pub fn source_gyro_full_scale_rad_s(source: &str) -> Option<f64> {
    let s = source.trim();
    if s.starts_with(SIMULATED_BOARD) {
        return Some(2000f64.to_radians());
    }
    tool_format(s).and_then(Format::gyro_full_scale_rad_s)
}

/// The gyro full scale a file of `format` with contents `bytes` declares, rad/s: its format's, except for
/// imu-lab's own CSV, whose `# source:` line names its source (`source_gyro_full_scale_rad_s`).
pub fn declared_gyro_full_scale_rad_s(format: Format, bytes: &[u8]) -> Option<f64> {
    declared(
        format,
        bytes,
        source_gyro_full_scale_rad_s,
        Format::gyro_full_scale_rad_s,
    )
}

/// The gyro sample convention a file of `format` with contents `bytes` declares, with the reason: its
/// format's (`Format::gyro_stamp_reason`), except for imu-lab's own CSV, whose `# source:` line says which
/// source it holds (`source_gyro_stamp_reason`; none: `None`).
pub fn declared_gyro_stamp_reason(
    format: Format,
    bytes: &[u8],
) -> Option<(GyroStamp, &'static str)> {
    declared(
        format,
        bytes,
        source_gyro_stamp_reason,
        Format::gyro_stamp_reason,
    )
}

/// `declared_gyro_stamp_reason` without the reason.
pub fn declared_gyro_stamp(format: Format, bytes: &[u8]) -> Option<GyroStamp> {
    declared_gyro_stamp_reason(format, bytes).map(|(s, _)| s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_source_declares_its_gyro_full_scale_or_none() {
        let dps2000 = Some(2000f64.to_radians());
        assert_eq!(
            source_gyro_full_scale_rad_s("simulated board (ideal sensors)"),
            dps2000
        );
        assert_eq!(source_gyro_full_scale_rad_s("x-io NGIMU file"), dps2000);
        assert_eq!(
            source_gyro_full_scale_rad_s("x-io CalInertialAndMag file"),
            dps2000
        );
        // The firmware board's range is in its config frame, PyShoe's IMU came in several ranges.
        assert_eq!(source_gyro_full_scale_rad_s(FIRMWARE_BOARD), None);
        assert_eq!(source_gyro_full_scale_rad_s("PyShoe trial file"), None);
        let csv = b"# source: simulated board (thesis's sensor errors, 6.3)\nt_s,acc_x\n";
        assert_eq!(
            declared_gyro_full_scale_rad_s(Format::Canonical, csv),
            dps2000
        );
        assert_eq!(
            declared_gyro_full_scale_rad_s(Format::Canonical, b"t_s,acc_x\n"),
            None
        );
        assert_eq!(
            declared_gyro_full_scale_rad_s(Format::XioNgimu, b""),
            dps2000
        );
    }

    #[test]
    fn each_source_declares_its_convention() {
        let sim = "simulated board (thesis's sensor errors, 6.3)";
        let fw = "TM4C123 + CJMCU-10DOF, firmware 0.1.0, MPU-9250+AK8963+BMP280, ASA 176/177/165";
        assert_eq!(source_gyro_stamp(sim), Some(GyroStamp::IntervalMean));
        assert_eq!(
            source_gyro_stamp("simulated board (ideal sensors)"),
            Some(GyroStamp::IntervalMean)
        );
        assert_eq!(source_gyro_stamp(fw), Some(GyroStamp::Instant));
        assert_eq!(source_gyro_stamp(FIRMWARE_BOARD), Some(GyroStamp::Instant));
        assert_eq!(
            source_gyro_stamp("board on Web Serial (not identified yet: no config frame)"),
            Some(GyroStamp::Instant)
        );
        assert_eq!(
            source_gyro_stamp("x-io NGIMU file"),
            Some(GyroStamp::Instant)
        );
        assert_eq!(
            source_gyro_stamp("x-io CalInertialAndMag file"),
            Some(GyroStamp::Instant)
        );
        assert_eq!(
            source_gyro_stamp("PyShoe trial file"),
            Some(GyroStamp::IntervalMean)
        );
        // Calibration loggers of whatever sensor, an imu-lab CSV that named no board, anything else: unknown.
        for unknown in [
            "imucal annotated session file",
            "MotionCal Raw: log file",
            "imu_tk four-column file",
            "imu-lab recording CSV file",
            "my phone",
            "",
        ] {
            assert_eq!(source_gyro_stamp(unknown), None, "{unknown}");
        }
    }

    #[test]
    fn named_sources_declare_what_their_originals_do() {
        // Every tool format's file: its name as `imported_source` writes it declares the format's convention.
        for f in TOOL_FORMATS {
            let name = imported_source(f, b"whatever");
            assert_eq!(name, format!("{} file", f.name()));
            assert_eq!(source_gyro_stamp(&name), f.gyro_stamp(), "{name}");
        }
        assert_eq!(imported_source(Format::XioNgimu, b""), "x-io NGIMU file");
        assert_eq!(
            imported_source(Format::XioCalInertialAndMag, b""),
            "x-io CalInertialAndMag file"
        );
        assert_eq!(imported_source(Format::PyShoe, b""), "PyShoe trial file");
        // An imu-lab CSV keeps the source it names; without one it is its own format's file.
        let csv = b"# imported\n# source: x-io NGIMU file\nt_s,gyr_x\n0,0\n";
        assert_eq!(imported_source(Format::Canonical, csv), "x-io NGIMU file");
        assert_eq!(
            imported_source(Format::Canonical, b"t_s,gyr_x\n0,0\n"),
            "imu-lab recording CSV file"
        );
        // The simulated boards: the page's two names, interval means either way.
        assert_eq!(
            simulated_board(&Distortions::thesis()),
            "simulated board (thesis's sensor errors, 6.3)"
        );
        assert_eq!(
            simulated_board(&Distortions::none()),
            "simulated board (ideal sensors)"
        );
        let mut own = Distortions::none();
        own.gyr.bias[0] = 0.01;
        for d in [Distortions::thesis(), Distortions::none(), own] {
            let name = simulated_board(&d);
            assert_eq!(
                source_gyro_stamp(&name),
                Some(GyroStamp::IntervalMean),
                "{name}"
            );
        }
        assert_ne!(simulated_board(&own), simulated_board(&Distortions::none()));
        // The firmware board identified by its config frame: point samples.
        let fw = firmware_board(
            [0, 1, 0],
            &["MPU-9250", "AK8963", "BMP280"],
            [176, 177, 165],
        );
        assert_eq!(
            fw,
            "TM4C123 + CJMCU-10DOF, firmware 0.1.0, MPU-9250+AK8963+BMP280, ASA 176/177/165"
        );
        assert_eq!(source_gyro_stamp(&fw), Some(GyroStamp::Instant));
    }

    #[test]
    fn an_imucal_sessions_acc_and_gyr_are_raw_counts() {
        let imucal = imported_source(Format::ImucalAnnotated, b"part,samples");
        assert_eq!(source_unit(&imucal, SensorKind::Accelerometer), RAW_COUNTS);
        assert_eq!(source_unit(&imucal, SensorKind::Gyrometer), RAW_COUNTS);
        assert_eq!(source_unit(&imucal, SensorKind::Magnetometer), "uT");
        // A converted copy names the session as its source: still counts.
        let copy = b"# source: imucal annotated session file\nt_s,acc_x,acc_y,acc_z\n0,1,2,3\n";
        assert_eq!(
            source_unit(
                &imported_source(Format::Canonical, copy),
                SensorKind::Accelerometer
            ),
            RAW_COUNTS
        );
        for si in [
            "imucal Ferraris session file",
            "x-io NGIMU file",
            SIMULATED_IDEAL_BOARD,
            FIRMWARE_BOARD,
            "imu-lab recording CSV file",
        ] {
            assert_eq!(source_unit(si, SensorKind::Accelerometer), "m/s^2", "{si}");
            assert_eq!(source_unit(si, SensorKind::Gyrometer), "rad/s", "{si}");
        }
    }

    #[test]
    fn an_imu_lab_csv_declares_its_stated_sources_convention_not_its_formats() {
        let csv = |source: &str| {
            format!(
                "\u{feff}# imu-lab recording\n# source: {source}\n# rate: 200 Hz\nt_s,gyr_x\n0,0\n"
            )
        };
        let sim = csv("simulated board (thesis's sensor errors, 6.3)");
        assert_eq!(
            declared_gyro_stamp(Format::Canonical, sim.as_bytes()),
            Some(GyroStamp::IntervalMean)
        );
        let fw = csv("TM4C123 + CJMCU-10DOF, firmware 0.1.0, MPU-9250+AK8963+BMP280, ASA 1/2/3");
        assert_eq!(
            declared_gyro_stamp(Format::Canonical, fw.as_bytes()),
            Some(GyroStamp::Instant)
        );
        // An x-io walk exported again from the page: x-io's convention.
        let xio = csv("x-io NGIMU file");
        assert_eq!(
            declared_gyro_stamp(Format::Canonical, xio.as_bytes()),
            Some(GyroStamp::Instant)
        );
        // No source line (a hand-written CSV, or one from imu-lab convert, decode or simulate before they wrote
        // theirs): nothing declared.
        assert_eq!(
            declared_gyro_stamp(Format::Canonical, b"t_s,gyr_x\n0,0\n"),
            None
        );
        // A source line after the header is data, not provenance.
        assert_eq!(stated_source(b"t_s,acc_x\n# source: x\n"), None);
        // Other formats declare their own, whatever the bytes.
        assert_eq!(
            declared_gyro_stamp(Format::PyShoe, b""),
            Some(GyroStamp::IntervalMean)
        );
        assert_eq!(
            declared_gyro_stamp(Format::XioNgimu, b"\xff\xfe"),
            Some(GyroStamp::Instant)
        );
        assert_eq!(declared_gyro_stamp(Format::MotionCal, b"Raw:1"), None);
        // Garbage, a cut multi-byte character, an empty file: no panic, nothing stated.
        assert_eq!(stated_source(b""), None);
        assert_eq!(stated_source(b"\xff\xfe\x00"), None);
        // "#\n" then 16-byte lines: the 4096-byte window ends inside an e-acute.
        let cut = format!("#\n{}", "# source: caf\u{e9}\n".repeat(300));
        assert!(std::str::from_utf8(&cut.as_bytes()[..4096]).is_err());
        assert_eq!(stated_source(cut.as_bytes()).as_deref(), Some("caf\u{e9}"));
        assert_eq!(stated_source(b"# source:   \nt_s\n"), None);
    }
}
