//! The entry-by-entry tables of chapter 6 (6.3.1-6.3.3) from one run of `thesis_experiments`: per
//! experiment, every entry of K / S_g / T and of the bias as the truth the simulator used, the value the
//! thesis prints, the thesis's method as run here and the improved method, the same columns as
//! docs/thesis-reproduction.md (`imu-lab reproduce`) but from the run at hand, so the Thesis screen can
//! show its own run's numbers. Matrices known only up to a rotation (the magnetometer's T_c = K^-1, the
//! norm-only PSO's T_a) are shown in the gauge closest to the truth (orthogonal Procrustes, rotations only,
//! as the reproduction's tables).

use crate::calibration::SensorModel;
use crate::simulation::gauge_alignment::{align_in, Gauge};
use crate::simulation::thesis_experiments::{printed_631, printed_632, Run, ThesisExperiments};
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

/// Entry names of a 3x3 matrix, row by row, in the thesis's subscripts.
pub const ENTRIES: [&str; 9] = ["x", "xy", "xz", "yx", "y", "yz", "zx", "zy", "z"];

/// One column: a heading, its 9 matrix entries (row by row, dimensionless) and 3 bias entries in
/// `bias_unit`, or why the method gave none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EntryColumn {
    pub heading: String,
    /// T (or K, S_g) row by row, then the bias; `None` when the method failed (`why`).
    pub entries: Option<[f64; 12]>,
    /// Unit of the three bias entries ("uT", "deg/s", "m/s^2").
    pub bias_unit: String,
    /// The method's failure, one sentence; empty when it gave entries.
    pub why: String,
}

/// One experiment's table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EntryTable {
    /// "6.3.1 Magnetometer".
    pub section: String,
    /// Name of the matrix ("K", "S_g", "T") and of the bias ("bias_m", ...), as the thesis writes them.
    pub matrix: String,
    pub bias: String,
    /// Decimals the thesis prints (3 for 6.3.1, 4 for 6.3.2-6.3.3).
    pub digits: usize,
    /// The truth first, the thesis's printed values second, then the methods run here.
    pub columns: Vec<EntryColumn>,
}

impl EntryTable {
    /// The row names: "K,x", ..., "bias_m,z".
    pub fn row_names(&self) -> Vec<String> {
        ENTRIES
            .iter()
            .map(|e| format!("{},{e}", self.matrix))
            .chain(["x", "y", "z"].iter().map(|a| format!("{},{a}", self.bias)))
            .collect()
    }
}

fn column(heading: &str, m: &SensorModel, bias_scale: f64, bias_unit: &str) -> EntryColumn {
    let mut e = [0.0; 12];
    for (i, v) in e.iter_mut().take(9).enumerate() {
        *v = m.t[(i / 3, i % 3)];
    }
    for k in 0..3 {
        e[9 + k] = m.bias[k] * bias_scale;
    }
    EntryColumn {
        heading: heading.to_string(),
        entries: Some(e),
        bias_unit: bias_unit.to_string(),
        why: String::new(),
    }
}

/// A method's column, its T shown through `shown` (the gauge), its bias times `bias_scale`.
fn run_column(
    heading: &str,
    run: &Run,
    shown: impl Fn(&Matrix3<f64>) -> Matrix3<f64>,
    bias_scale: f64,
    bias_unit: &str,
) -> EntryColumn {
    match run {
        Ok(e) => column(
            heading,
            &SensorModel {
                t: shown(&e.model.t),
                bias: e.model.bias,
            },
            bias_scale,
            bias_unit,
        ),
        Err(why) => EntryColumn {
            heading: heading.to_string(),
            entries: None,
            bias_unit: bias_unit.to_string(),
            why: why.clone(),
        },
    }
}

/// The three tables of 6.3.1-6.3.3 from `e`.
pub fn entry_tables(e: &ThesisExperiments) -> Vec<EntryTable> {
    let deg = 180.0 / std::f64::consts::PI;
    let mag = {
        let truth = e.mag.truth;
        let gauge = |t: &Matrix3<f64>| align_in(t, &truth.t, Gauge::Rotation);
        let mut columns = vec![
            column("truth (K, 6.3.1)", &truth, 1.0, "uT"),
            column("thesis printed", &printed_631(), 1.0, "uT"),
            run_column(
                "thesis EKF, centroid start",
                &e.mag.thesis_centroid,
                gauge,
                1.0,
                "uT",
            ),
        ];
        if let Some(r) = &e.mag.thesis_as_printed {
            columns.push(run_column(
                "thesis EKF, start as printed",
                r,
                gauge,
                1.0,
                "uT",
            ));
        }
        columns.push(run_column(
            "improved (ALS)",
            &e.mag.improved,
            gauge,
            1.0,
            "uT",
        ));
        EntryTable {
            section: "6.3.1 Magnetometer".into(),
            matrix: "K".into(),
            bias: "bias_m".into(),
            digits: 3,
            columns,
        }
    };
    let gyro = {
        let truth = e.gyro.truth;
        let as_is = |t: &Matrix3<f64>| *t;
        EntryTable {
            section: "6.3.2 Gyrometer".into(),
            matrix: "S_g".into(),
            bias: "bias_g".into(),
            digits: 4,
            columns: vec![
                column("truth (S_g, 6.3.2)", &truth, deg, "deg/s"),
                // Printed without a unit; the simulator reads deg/s.
                column("thesis printed", &printed_632(), 1.0, "unit not printed"),
                // Eq. 5.23 adds bias_g to the magnetometer vector: uT.
                run_column("thesis EKF", &e.gyro.thesis, as_is, 1.0, "uT"),
                run_column("improved", &e.gyro.improved, as_is, deg, "deg/s"),
            ],
        }
    };
    let accel = {
        let truth = e.accel.truth;
        let gauge = |t: &Matrix3<f64>| align_in(t, &truth.t, Gauge::Rotation);
        EntryTable {
            section: "6.3.3 Accelerometer".into(),
            matrix: "T".into(),
            bias: "bias_a".into(),
            digits: 4,
            columns: vec![
                column("truth (T, 6.3.3)", &truth, 1.0, "m/s^2"),
                // 6.3.3 prints 6.3.2's table digit for digit.
                column("thesis printed", &printed_632(), 1.0, "m/s^2"),
                run_column(
                    "thesis PSO, 6 poses",
                    &e.accel.thesis_six,
                    gauge,
                    1.0,
                    "m/s^2",
                ),
                run_column(
                    "thesis PSO, 12 poses",
                    &e.accel.thesis_twelve,
                    gauge,
                    1.0,
                    "m/s^2",
                ),
                run_column(
                    "improved gyro-aided, 6 poses",
                    &e.accel.improved,
                    |t| *t,
                    1.0,
                    "m/s^2",
                ),
            ],
        }
    };
    vec![mag, gyro, accel]
}
