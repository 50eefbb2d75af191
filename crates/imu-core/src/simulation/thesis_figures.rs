//! The time series behind the thesis's figures 6.1-6.12, drawn from the runs of `thesis_experiments`, the
//! same runs `imu-lab reproduce` (docs/thesis-reproduction.md) makes its tables from: the same presets, seed,
//! passes and options.
//!
//! - 6.1-6.3 (6.3.1): magnetometer per axis, uT: ideal (true field in the body frame), raw, corrected by the
//!   thesis EKF (centroid start) and by the improved ellipsoid fit (`SensorModel::correct_all`).
//! - 6.4-6.6 (6.3.2): gyrometer per axis, deg/s: ideal (true body rate), raw, corrected by the thesis EKF and by
//!   the improved fit (the magnetometer taken as calibrated with its true model, as in the reproduction).
//! - 6.7-6.9 (6.3.3): accelerometer per axis, m/s^2, on the six still poses at 1000 Hz: ideal (true specific
//!   force), raw, corrected by the thesis PSO (run on 12 poses: its norm cost needs 9 or more) and by the improved
//!   gyro-aided fit on the six poses.
//! - 6.10-6.12 (6.4): position per axis, m, on the 1 m stop-and-go: truth against the thesis pipeline (gravity
//!   removal and double integration), noise-free and with the datasheet noise.
//!
//! Models known only up to a rotation (the magnetometer's K, the norm-only PSO's T) correct into a rotated
//! frame; they are applied in the gauge closest to the truth (orthogonal Procrustes, as the reproduction's
//! tables show them), so that "corrected x" can be compared with "ideal x".

use crate::calibration::SensorModel;
use crate::progress::Progress;
use crate::simulation::thesis_experiments::{
    thesis_experiments, AccelExperiment, DistanceExperiment, Estimate, ExperimentError,
    ExperimentOptions, GyroExperiment, MagExperiment, NoClock, Run,
};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

pub use crate::simulation::gauge_alignment::align_gauge;

/// Which runs to make; the defaults are those of `imu-lab reproduce`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FigureOptions {
    /// Simulation seed (reproduce: 1).
    pub seed: u64,
    /// Passes of the thesis magnetometer EKF (6.3.1: 300).
    pub mag_passes: usize,
    /// Passes of the thesis gyrometer EKF (6.3.2: 1000, its bias settling after 1000).
    pub gyro_passes: usize,
    /// At most this many points per trace (every k-th sample kept).
    pub max_points: usize,
}

impl Default for FigureOptions {
    fn default() -> Self {
        FigureOptions {
            seed: 1,
            mag_passes: 300,
            gyro_passes: 1000,
            max_points: 2000,
        }
    }
}

/// One curve of a figure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// "ideal", "raw", "thesis EKF", ...
    pub name: String,
    /// One value per `Figure::t_s`, in the figure's unit.
    pub values: Vec<f64>,
    /// RMS of (this - ideal) over every sample of the run (not only the points kept), the figure's unit.
    pub rms_vs_ideal: f64,
}

/// One thesis figure: one axis of one sensor (or of the position).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Figure {
    /// The thesis's number, "6.1".
    pub number: String,
    /// "Magnetometer x".
    pub title: String,
    /// Unit of every trace ("uT", "deg/s", "m/s^2", "m").
    pub unit: String,
    /// What the thesis's figure shows and what this run shows, one sentence.
    pub caption: String,
    /// s, decimated.
    pub t_s: Vec<f64>,
    /// The ideal (or true) trace first.
    pub traces: Vec<Trace>,
}

/// Figures 6.1-6.12, the one-line notes on runs that failed or differ from the thesis, and the run's
/// entry-by-entry tables of 6.3.1-6.3.3 (`thesis_tables`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ThesisFigures {
    pub figures: Vec<Figure>,
    pub notes: Vec<String>,
    #[serde(default)]
    pub tables: Vec<crate::simulation::thesis_tables::EntryTable>,
}

/// Why the figures could not be made (a simulation failed, or cancelled).
pub type FigureError = ExperimentError;

/// The per-axis series of `per_axis` curves over `t_s`, as three figures.
struct Builder<'a> {
    stride: usize,
    t_s: &'a [f64],
    ideal: Vec<Vector3<f64>>,
    curves: Vec<(String, Vec<Vector3<f64>>)>,
}

impl<'a> Builder<'a> {
    fn new(t_s: &'a [f64], ideal: Vec<Vector3<f64>>, max_points: usize) -> Self {
        Builder {
            stride: t_s.len().div_ceil(max_points.max(2)).max(1),
            t_s,
            ideal,
            curves: Vec::new(),
        }
    }

    fn add(&mut self, name: impl Into<String>, v: Vec<Vector3<f64>>, notes: &mut Vec<String>) {
        let name = name.into();
        if v.len() != self.ideal.len() || v.iter().any(|x| !x.iter().all(|c| c.is_finite())) {
            notes.push(format!(
                "{name}: the corrected series is not finite (or not as long as the run): not drawn"
            ));
            return;
        }
        self.curves.push((name, v));
    }

    fn figures(&self, first: usize, sensor: &str, unit: &str, captions: [&str; 3]) -> Vec<Figure> {
        let keep = |v: &[f64]| v.iter().step_by(self.stride).copied().collect::<Vec<_>>();
        (0..3)
            .map(|axis| {
                let ideal: Vec<f64> = self.ideal.iter().map(|v| v[axis]).collect();
                let trace = |name: &str, vals: Vec<f64>| Trace {
                    name: name.to_string(),
                    rms_vs_ideal: rms_diff(&vals, &ideal),
                    values: keep(&vals),
                };
                let mut traces = vec![trace("ideal", ideal.clone())];
                for (name, v) in &self.curves {
                    traces.push(trace(name, v.iter().map(|x| x[axis]).collect()));
                }
                Figure {
                    number: format!("6.{}", first + axis),
                    title: format!("{sensor} {}", ["x", "y", "z"][axis]),
                    unit: unit.to_string(),
                    caption: captions[axis].to_string(),
                    t_s: keep(self.t_s),
                    traces,
                }
            })
            .collect()
    }
}

fn rms_diff(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len()).max(1) as f64;
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / n).sqrt()
}

fn aligned(m: &SensorModel, truth: &SensorModel) -> SensorModel {
    SensorModel {
        t: align_gauge(&m.t, &truth.t),
        bias: m.bias,
    }
}

impl Builder<'_> {
    /// A calibration run's corrected series under `name`, or a note on why the run failed (`what: reason`).
    fn add_run(
        &mut self,
        run: &Run,
        name: impl FnOnce(&Estimate) -> String,
        correct: impl FnOnce(&SensorModel) -> Vec<Vector3<f64>>,
        what: &str,
        notes: &mut Vec<String>,
    ) {
        match run {
            Ok(e) => self.add(name(e), correct(&e.model), notes),
            Err(why) => notes.push(format!("{what}: {why}")),
        }
    }
}

/// 6.3.1: figures 6.1-6.3.
fn mag_figures(e: &MagExperiment, o: &FigureOptions, notes: &mut Vec<String>) -> Vec<Figure> {
    let s = &e.sim;
    let raw = s.recording.mag.clone().unwrap_or_default();
    let mut b = Builder::new(&s.recording.t_s, s.truth.mag.clone(), o.max_points);
    b.add("raw", raw.clone(), notes);
    let correct = |m: &SensorModel| aligned(m, &e.truth).correct_all(&raw);
    b.add_run(
        &e.thesis_centroid,
        |r| format!("thesis EKF ({} passes)", r.passes),
        correct,
        "6.3.1 thesis EKF",
        notes,
    );
    b.add_run(
        &e.improved,
        |_| "improved (ellipsoid fit)".into(),
        correct,
        "6.3.1 improved",
        notes,
    );
    b.figures(
        1,
        "Magnetometer",
        "uT",
        [
            "Fig. 6.1, 6.3.1: magnetometer x, ideal (true field in the body frame) against raw and corrected; the thesis: \"matches almost perfectly\".",
            "Fig. 6.2, 6.3.1: magnetometer y; the thesis: \"does not match the ideal signal as well\".",
            "Fig. 6.3, 6.3.1: magnetometer z; the thesis: \"matches the ideal data\" after 300 iterations.",
        ],
    )
}

/// 6.3.2: figures 6.4-6.6.
fn gyro_figures(e: &GyroExperiment, o: &FigureOptions, notes: &mut Vec<String>) -> Vec<Figure> {
    let s = &e.sim;
    let deg = 180.0 / std::f64::consts::PI;
    let to_deg = |v: &[Vector3<f64>]| v.iter().map(|x| x * deg).collect::<Vec<_>>();
    let raw = s.recording.gyr.clone().unwrap_or_default();
    let mut b = Builder::new(&s.recording.t_s, to_deg(&s.truth.gyr), o.max_points);
    b.add("raw", to_deg(&raw), notes);
    let correct = |m: &SensorModel| to_deg(&m.correct_all(&raw));
    b.add_run(
        &e.thesis,
        |r| format!("thesis EKF ({} passes)", r.passes),
        correct,
        "6.3.2 thesis EKF",
        notes,
    );
    b.add_run(
        &e.improved,
        |_| "improved".into(),
        correct,
        "6.3.2 improved",
        notes,
    );
    notes.push("6.3.2: the thesis EKF's bias_g is added to the magnetometer vector (Eq. 5.23, uT), so applied to the rate its correction is offset; its S_g stays near I (see docs/thesis-reproduction.md).".into());
    b.figures(
        4,
        "Gyrometer",
        "deg/s",
        [
            "Fig. 6.4, 6.3.2: gyrometer x, ideal (true body rate) against raw and corrected; the thesis: \"matches closely\".",
            "Fig. 6.5, 6.3.2: gyrometer y; the thesis: \"also matches closely\".",
            "Fig. 6.6, 6.3.2: gyrometer z; the thesis: \"does not match the ideal signal as well\".",
        ],
    )
}

/// 6.3.3: figures 6.7-6.9.
fn accel_figures(e: &AccelExperiment, o: &FigureOptions, notes: &mut Vec<String>) -> Vec<Figure> {
    let six = &e.six;
    let raw = six.recording.acc.clone().unwrap_or_default();
    let mut b = Builder::new(&six.recording.t_s, six.truth.acc.clone(), o.max_points);
    b.add("raw", raw.clone(), notes);
    b.add_run(
        &e.thesis_twelve,
        |_| "thesis PSO (12 poses)".into(),
        |m| aligned(m, &e.truth).correct_all(&raw),
        "6.3.3 thesis PSO",
        notes,
    );
    b.add_run(
        &e.improved,
        |_| "improved gyro-aided (6 poses)".into(),
        |m| m.correct_all(&raw),
        "6.3.3 improved",
        notes,
    );
    notes.push("6.3.3: the thesis PSO runs on 12 poses (its norm cost needs 9 or more; on the six poses it refuses) and is applied to the six poses' raw data; its bounds of +-2 exclude bias_a,x = 2.5 and bias_a,z = -3.1.".into());
    b.figures(
        7,
        "Accelerometer",
        "m/s^2",
        [
            "Fig. 6.7, 6.3.3: accelerometer x over the six still poses, ideal (true specific force) against raw and corrected; the thesis: \"closely matched\".",
            "Fig. 6.8, 6.3.3: accelerometer y; the thesis: \"also closely matched\".",
            "Fig. 6.9, 6.3.3: accelerometer z; the thesis: \"closely matched\".",
        ],
    )
}

/// 6.4: figures 6.10-6.12 (the thesis pipeline's tracks; the zero-velocity filter's are the tables').
fn distance_figures(
    e: &DistanceExperiment,
    o: &FigureOptions,
    notes: &mut Vec<String>,
) -> Vec<Figure> {
    let Some(clean) = e.runs.first() else {
        notes.push("6.4: no stop-and-go run: not drawn".into());
        return Vec::new();
    };
    let mut b = Builder::new(
        &clean.sim.recording.t_s,
        clean.sim.truth.position_m.clone(),
        o.max_points,
    );
    for (name, run) in [
        "thesis pipeline, noise-free",
        "thesis pipeline, datasheet noise",
    ]
    .into_iter()
    .zip(&e.runs)
    {
        match &run.thesis {
            Ok(t) => b.add(name, t.position_m.clone(), notes),
            Err(why) => notes.push(format!("6.4 {name}: {why}")),
        }
    }
    b.figures(
        10,
        "Position",
        "m",
        [
            "Fig. 6.10, 6.4: position x on a 1 m stop-and-go (3 legs), truth against the thesis pipeline (gravity removal, double integration); the thesis: \"perfectly matched\".",
            "Fig. 6.11, 6.4: position y; the thesis: \"perfectly matched\".",
            "Fig. 6.12, 6.4: position z; the thesis: \"perfectly matched\".",
        ],
    )
}

/// Figures 6.1-6.12 from the reproduction's runs (`thesis_experiments`, without the diverging printed-start
/// magnetometer EKF and without a clock). Progress runs 0..1 over the four experiments (the thesis gyro EKF
/// is most of it); a `false` from `progress` stops with `FigureError::Cancelled`.
pub fn thesis_figures(
    o: &FigureOptions,
    progress: &mut dyn Progress,
) -> Result<ThesisFigures, FigureError> {
    let runs = ExperimentOptions {
        seed: o.seed,
        mag_passes: o.mag_passes,
        gyro_passes: o.gyro_passes,
        mag_printed_start: false,
    };
    let e = thesis_experiments(&runs, progress, &NoClock)?;
    let mut notes = Vec::new();
    let mut figures = mag_figures(&e.mag, o, &mut notes);
    figures.extend(gyro_figures(&e.gyro, o, &mut notes));
    figures.extend(accel_figures(&e.accel, o, &mut notes));
    figures.extend(distance_figures(&e.distance, o, &mut notes));
    let tables = crate::simulation::thesis_tables::entry_tables(&e);
    Ok(ThesisFigures {
        figures,
        notes,
        tables,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    fn rms(f: &Figure, prefix: &str) -> f64 {
        f.traces
            .iter()
            .find(|t| t.name.starts_with(prefix))
            .unwrap_or_else(|| panic!("{}: no trace {prefix}", f.number))
            .rms_vs_ideal
    }

    #[test]
    fn twelve_figures_from_the_reproduction_runs_with_few_passes() {
        let o = FigureOptions {
            mag_passes: 20,
            gyro_passes: 3,
            max_points: 1500,
            ..FigureOptions::default()
        };
        let mut last = 0.0;
        let mut monotone = true;
        let mut p = |f: f64, _: &str| {
            monotone &= f >= last - 1e-12;
            last = f;
            true
        };
        let r = thesis_figures(&o, &mut p).unwrap();
        assert!(
            monotone && (last - 1.0).abs() < 1e-12,
            "progress ended at {last}"
        );
        for f in &r.figures {
            let all: Vec<String> = f
                .traces
                .iter()
                .map(|t| format!("{} {:.4}", t.name, t.rms_vs_ideal))
                .collect();
            eprintln!("{} ({}): {}", f.number, f.unit, all.join(", "));
        }
        let numbers: Vec<&str> = r.figures.iter().map(|f| f.number.as_str()).collect();
        let want: Vec<String> = (1..=12).map(|i| format!("6.{i}")).collect();
        assert_eq!(numbers, want);
        for f in &r.figures {
            assert!(
                f.t_s.len() <= 1500 && f.t_s.len() > 500,
                "{}: {}",
                f.number,
                f.t_s.len()
            );
            assert_eq!(f.traces[0].name, "ideal");
            assert_eq!(f.traces[0].rms_vs_ideal, 0.0);
            for t in &f.traces {
                assert_eq!(t.values.len(), f.t_s.len(), "{} {}", f.number, t.name);
            }
        }
        // 6.3.1 at 20 dB: the field is 52 uT, so the raw reading is tens of uT off (bias -21.5, 11, -50.3 and
        // K); the improved fit leaves about the noise (52 uT / 10 / sqrt(3) = 3 uT per axis).
        for f in &r.figures[0..3] {
            assert!(rms(f, "raw") > 8.0, "{}: raw {}", f.number, rms(f, "raw"));
            assert!(
                rms(f, "improved") < 4.0,
                "{}: {}",
                f.number,
                rms(f, "improved")
            );
            assert_eq!(f.traces.len(), 4, "{}: {:?}", f.number, r.notes);
        }
        // 6.3.2 at 20 dB (noise 10 % of the signal on every axis): the improved fit corrects S_g,x = 1.76 and the
        // biases (2.5, -1.1, -3.1 deg/s), leaving the noise.
        for f in &r.figures[3..6] {
            assert!(
                rms(f, "improved") < rms(f, "raw"),
                "{}: improved {} raw {}",
                f.number,
                rms(f, "improved"),
                rms(f, "raw")
            );
        }
        assert!(rms(&r.figures[3], "improved") < 0.5 * rms(&r.figures[3], "raw"));
        // 6.3.3: still poses; the gyro-aided fit recovers the specific force to the 20 dB noise.
        for f in &r.figures[6..9] {
            assert!(
                rms(f, "improved") < rms(f, "raw"),
                "{}: improved {} raw {}",
                f.number,
                rms(f, "improved"),
                rms(f, "raw")
            );
            assert!(
                rms(f, "improved") < 1.0,
                "{}: {}",
                f.number,
                rms(f, "improved")
            );
        }
        // 6.4: noise-free, the thesis pipeline follows the 1 m legs within 2 cm RMS on x; the truth goes 3 m.
        let x = &r.figures[9];
        let reach = x.traces[0]
            .values
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(reach > 0.9, "truth x reaches {reach} m");
        assert!(
            rms(x, "thesis pipeline, noise-free") < 0.02,
            "{}",
            rms(x, "thesis pipeline, noise-free")
        );
        assert!(rms(x, "thesis pipeline, datasheet") > rms(x, "thesis pipeline, noise-free"));
        // The run's entry tables (6.3.1-6.3.3): the truth column is the simulated distortion, the improved
        // methods land on it, the thesis PSO on six poses says why it gave nothing.
        assert_eq!(r.tables.len(), 3);
        let col = |t: usize, head: &str| {
            r.tables[t]
                .columns
                .iter()
                .find(|c| c.heading.starts_with(head))
                .unwrap_or_else(|| panic!("table {t}: no column {head}"))
                .clone()
        };
        let truth_mag = col(0, "truth").entries.unwrap();
        assert!((truth_mag[0] - 1.376).abs() < 1e-9 && (truth_mag[11] + 50.3).abs() < 1e-9);
        assert_eq!(r.tables[0].row_names()[11], "bias_m,z");
        let imp = col(0, "improved").entries.unwrap();
        for k in 0..9 {
            assert!(
                (imp[k] - truth_mag[k]).abs() < 0.01,
                "K entry {k}: {} vs {}",
                imp[k],
                truth_mag[k]
            );
        }
        for k in 9..12 {
            assert!(
                (imp[k] - truth_mag[k]).abs() < 0.2,
                "bias_m {k}: {} vs {}",
                imp[k],
                truth_mag[k]
            );
        }
        let truth_gyr = col(1, "truth").entries.unwrap();
        assert!(
            (truth_gyr[0] - 1.76).abs() < 1e-9 && (truth_gyr[9] - 2.5).abs() < 1e-9,
            "{truth_gyr:?}"
        );
        assert_eq!(col(1, "truth").bias_unit, "deg/s");
        assert_eq!(col(1, "thesis EKF").bias_unit, "uT");
        let g = col(1, "improved").entries.unwrap();
        assert!(
            (g[0] - 1.76).abs() < 0.05 && (g[9] - 2.5).abs() < 0.5,
            "{g:?}"
        );
        let truth_acc = col(2, "truth").entries.unwrap();
        let a = col(2, "improved").entries.unwrap();
        for k in 0..12 {
            assert!(
                (a[k] - truth_acc[k]).abs() < 0.01,
                "T/bias_a entry {k}: {} vs {}",
                a[k],
                truth_acc[k]
            );
        }
        let six = col(2, "thesis PSO, 6 poses");
        assert!(
            six.entries.is_none() && six.why.contains("at least 9"),
            "{}",
            six.why
        );
        // The result crosses postMessage as JSON.
        let json = serde_json::to_string(&r).unwrap();
        let back: ThesisFigures = serde_json::from_str(&json).unwrap();
        assert_eq!(back.tables.len(), 3);
        for (ta, tb) in back.tables.iter().zip(&r.tables) {
            for (ca, cb) in ta.columns.iter().zip(&tb.columns) {
                assert_eq!(
                    (&ca.heading, &ca.bias_unit, &ca.why),
                    (&cb.heading, &cb.bias_unit, &cb.why)
                );
                if let (Some(a), Some(b)) = (ca.entries, cb.entries) {
                    assert!(
                        a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12),
                        "{}",
                        ca.heading
                    );
                } else {
                    assert_eq!(ca.entries.is_none(), cb.entries.is_none());
                }
            }
        }
        assert_eq!(back.figures.len(), 12);
        for (a, b) in back.figures.iter().zip(&r.figures) {
            assert_eq!(
                (&a.number, &a.caption, a.traces.len()),
                (&b.number, &b.caption, b.traces.len())
            );
            for (ta, tb) in a.traces.iter().zip(&b.traces) {
                let d = ta
                    .values
                    .iter()
                    .zip(&tb.values)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max);
                assert!(d < 1e-9, "{} {}: {d}", a.number, ta.name);
            }
        }
    }

    #[test]
    fn cancel_stops_and_gauge_alignment_undoes_a_rotation() {
        let o = FigureOptions {
            mag_passes: 5,
            gyro_passes: 2,
            ..FigureOptions::default()
        };
        let e = thesis_figures(&o, &mut |f: f64, _: &str| f < 0.05).unwrap_err();
        assert_eq!(e, FigureError::Cancelled);
        let t = Matrix3::new(1.376, 0.01, -0.04, 0.01, 0.98, -0.09, 0.04, -0.03, 0.8123);
        let q = *nalgebra::Rotation3::from_euler_angles(0.3, -1.1, 2.0).matrix();
        assert!((align_gauge(&(t * q), &t) - t).amax() < 1e-12);
    }
}
