//! `imu-lab reproduce --out docs/thesis-reproduction.md`: chapter 6 of the thesis (6.3.1, 6.3.2, 6.3.3, 6.4)
//! run here on the simulator's thesis presets, one table per experiment: every entry of K / S_g / T and bias as
//! (truth, thesis printed, thesis method run here, improved method), with passes and time. Where the method as
//! written cannot give the printed value, the table says so and why, in one line each.
//!
//! Matrices known only up to a rotation (the magnetometer's T_c = K^-1, the thesis PSO's norm-only T_a) are
//! shown in the gauge closest to the truth (orthogonal Procrustes: T_est Q, Q the rotation minimising
//! |T_est Q - T_true|); their gauge-free error is given beside (K^T K or T T^T).

use clap::Args as ClapArgs;
use imu_core::calibration::SensorModel;
use imu_core::navigation::position::TrackMethod;
use imu_core::simulation::gauge_alignment::{align_in, ktk_error, ttt_error, Gauge};
use imu_core::simulation::thesis_experiments::{
    printed_631, printed_632, thesis_experiments, AccelExperiment, Clock, DistanceExperiment,
    Estimate, ExperimentOptions, GyroExperiment, MagExperiment, Run,
};
use imu_core::Silent;
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// Reproduce chapter 6 (6.3.1-6.4) entry by entry and write the tables as Markdown.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// Where to write the Markdown (e.g. docs/thesis-reproduction.md).
    #[arg(long)]
    pub out: PathBuf,
    /// Simulation seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Passes of the thesis magnetometer EKF (6.3.1 ran 300).
    #[arg(long, default_value_t = 300)]
    pub mag_passes: usize,
    /// Passes of the thesis gyrometer EKF (6.3.2 ran "a large number", its bias settling after 1000).
    #[arg(long, default_value_t = 1000)]
    pub gyro_passes: usize,
}

/// Entry names of a 3x3 matrix, row by row, in the thesis's subscripts.
const ENTRIES: [&str; 9] = ["x", "xy", "xz", "yx", "y", "yz", "zx", "zy", "z"];

/// The estimate in the gauge closest to the truth, rotations only (the tables' convention).
fn align(t_est: &Matrix3<f64>, truth: &Matrix3<f64>) -> Matrix3<f64> {
    align_in(t_est, truth, Gauge::Rotation)
}

/// One column of a table: its heading and 12 values (9 matrix entries, 3 bias entries), or a reason.
struct Column {
    heading: String,
    values: Result<([f64; 9], [f64; 3]), String>,
}

fn column(
    heading: impl Into<String>,
    t: &Matrix3<f64>,
    b: &Vector3<f64>,
    bias_scale: f64,
) -> Column {
    let mut m = [0.0; 9];
    for (i, v) in m.iter_mut().enumerate() {
        *v = t[(i / 3, i % 3)];
    }
    Column {
        heading: heading.into(),
        values: Ok((m, [b.x * bias_scale, b.y * bias_scale, b.z * bias_scale])),
    }
}

fn failed(heading: impl Into<String>, why: String) -> Column {
    Column {
        heading: heading.into(),
        values: Err(why),
    }
}

/// The Markdown table of `cols` with matrix entries `mat` and bias entries `bias`, `digits` decimals.
fn table(out: &mut String, mat: &str, bias: &str, cols: &[Column], digits: usize) {
    let _ = write!(out, "| entry |");
    for c in cols {
        let _ = write!(out, " {} |", c.heading);
    }
    let _ = write!(out, "\n|---|");
    for _ in cols {
        let _ = write!(out, "---:|");
    }
    out.push('\n');
    for row in 0..12 {
        let name = if row < 9 {
            format!("{mat},{}", ENTRIES[row])
        } else {
            format!("{bias},{}", ["x", "y", "z"][row - 9])
        };
        let _ = write!(out, "| {name} |");
        for c in cols {
            match &c.values {
                Ok((m, b)) => {
                    let v = if row < 9 { m[row] } else { b[row - 9] };
                    let _ = write!(out, " {v:.digits$} |");
                }
                Err(_) => {
                    let _ = write!(out, " - |");
                }
            }
        }
        out.push('\n');
    }
    for c in cols {
        if let Err(why) = &c.values {
            let _ = writeln!(out, "\n*{}*: {why}", c.heading);
        }
    }
    out.push('\n');
}

/// The wall clock of this process (the core takes time from its caller: `Instant` panics on wasm32).
struct Wall(Instant);

impl Clock for Wall {
    fn now_s(&self) -> Option<f64> {
        Some(self.0.elapsed().as_secs_f64())
    }
}

/// A run's wall time, s (NaN if it was not timed).
fn secs(e: &Estimate) -> f64 {
    e.elapsed_s.unwrap_or(f64::NAN)
}

/// The first two columns of a table: the truth (its bias times `bias_scale`) and the thesis's printed values.
fn truth_and_printed(
    heading: &str,
    truth: &SensorModel,
    bias_scale: f64,
    printed: &SensorModel,
) -> Vec<Column> {
    vec![
        column(heading, &truth.t, &truth.bias, bias_scale),
        column("thesis printed", &printed.t, &printed.bias, 1.0),
    ]
}

/// One method's column under `heading` (its T as `shown`, its bias times `bias_scale`) and its summary line,
/// or the column's failure reason.
fn method_column(
    cols: &mut Vec<Column>,
    lines: &mut Vec<String>,
    heading: &str,
    run: &Run,
    shown: impl FnOnce(&Matrix3<f64>) -> Matrix3<f64>,
    bias_scale: f64,
    summary: impl FnOnce(&Estimate) -> String,
) {
    match run {
        Ok(e) => {
            lines.push(summary(e));
            cols.push(column(
                heading,
                &shown(&e.model.t),
                &e.model.bias,
                bias_scale,
            ));
        }
        Err(why) => cols.push(failed(heading, why.clone())),
    }
}

/// The summary lines and notes under a table, as bullets.
fn bullets(out: &mut String, lines: &[String]) {
    for l in lines {
        let _ = writeln!(out, "- {l}");
    }
    out.push('\n');
}

/// 6.3.1: the magnetometer, 20000 tumbling samples, 20 dB.
fn mag_631(out: &mut String, args: &Args, e: &MagExperiment) -> Result<(), String> {
    let truth = e.truth;
    let mut cols = truth_and_printed("truth (K, 6.3.1)", &truth, 1.0, &printed_631());
    let mut lines = Vec::new();
    let gauge = |t: &Matrix3<f64>| align(t, &truth.t);
    let thesis_line = |name: &'static str| {
        move |r: &Estimate| {
            format!(
                "{name}: {} passes, {:.2} s, K^T K error {:.2} %, bias error {:.3} uT (max entry)",
                r.passes,
                secs(r),
                100.0 * ktk_error(&r.model.t, &truth.t),
                (r.model.bias - truth.bias).amax()
            )
        }
    };
    for (name, run) in [
        ("thesis EKF, centroid start", Some(&e.thesis_centroid)),
        ("thesis EKF, start as printed", e.thesis_as_printed.as_ref()),
    ] {
        if let Some(run) = run {
            method_column(
                &mut cols,
                &mut lines,
                name,
                run,
                gauge,
                1.0,
                thesis_line(name),
            );
        }
    }
    method_column(
        &mut cols,
        &mut lines,
        "improved (ALS)",
        &e.improved,
        gauge,
        1.0,
        |r| {
            format!(
            "improved (adjusted least-squares ellipsoid): {} passes, {:.3} s, K^T K error {:.3} %, bias error {:.3} uT (max entry)",
            r.passes,
            secs(r),
            100.0 * ktk_error(&r.model.t, &truth.t),
            (r.model.bias - truth.bias).amax()
        )
        },
    );
    let d = e.printed_start_distance_ut.clone()?;
    let notes = [
        format!("**The printed start cannot converge on this distortion.** x0 of 6.3.1 has zero bias, but the origin lies outside the data ellipsoid (|K (0 - bias_m)| = {d:.1} uT > B = 52.09 uT), so the EKF slides to the degenerate big-sphere solution (K shrinks, the bias runs away). Started at the data centroid with K0 scaled to the field, everything else as printed (R = 1e6, Q = 1e-8 I, M0 = 1e-4 I), it converges."),
        "The simulator applies the printed K as the distortion T_c (6.3.1: K \"is used to simulate\"); the thesis's K_est is close to K, so it too compares the estimate of the simulating matrix with it. The estimates shown are T_c = K_EKF^-1 in the gauge closest to the truth (K is known only up to a rotation); the gauge-free error is K^T K.".into(),
    ];
    let _ = writeln!(out, "## 6.3.1 Magnetometer\n");
    let _ = writeln!(
        out,
        "Preset `thesis631`, seed {}: 20000 tumbling samples at 200 Hz, 20 dB SNR, field 52.0854 uT. Bias in uT.\n",
        args.seed
    );
    table(out, "K", "bias_m", &cols, 3);
    bullets(out, &lines);
    bullets(out, &notes);
    Ok(())
}

/// 6.3.2: the gyrometer against the calibrated magnetometer, 20000 rotation samples, 20 dB.
fn gyro_632(out: &mut String, args: &Args, e: &GyroExperiment) {
    let truth = e.truth;
    let deg = 180.0 / std::f64::consts::PI;
    let mut cols = truth_and_printed(
        "truth (S_g, 6.3.2; bias deg/s)",
        &truth,
        deg,
        &printed_632(),
    );
    let mut lines = Vec::new();
    let (thesis_sx, thesis_err) = match &e.thesis {
        Ok(r) => (r.model.t[(0, 0)], (r.model.t - truth.t).amax()),
        Err(_) => (f64::NAN, f64::NAN),
    };
    let as_is = |t: &Matrix3<f64>| *t;
    method_column(
        &mut cols,
        &mut lines,
        "thesis EKF (bias uT)",
        &e.thesis,
        as_is,
        1.0,
        |r| {
            format!(
            "thesis EKF (Eq. 5.21-5.27, R = 1e8 I3, Q = 1e-10 I12): {} passes, {:.2} s, S_g max entry error {:.4}, residual {:.3} uT",
            r.passes,
            secs(r),
            (r.model.t - truth.t).amax(),
            r.residual_rms.unwrap_or(f64::NAN)
        )
        },
    );
    method_column(
        &mut cols,
        &mut lines,
        "improved (bias deg/s)",
        &e.improved,
        as_is,
        deg,
        |r| {
            format!(
            "improved (calibrated rate rotates the magnetometer, Levenberg-Marquardt): {} iterations, {:.2} s, T_g max entry error {:.5}, bias max error {:.5} deg/s",
            r.passes,
            secs(r),
            (r.model.t - truth.t).amax(),
            (r.model.bias - truth.bias).amax() * deg
        )
        },
    );
    let _ = writeln!(out, "## 6.3.2 Gyrometer\n");
    let _ = writeln!(
        out,
        "Preset `thesis632`, seed {}: 20000 samples of rotations about every axis at 200 Hz, 20 dB SNR; the magnetometer taken as calibrated with its true model (the thesis uses \"the calibrated magnetometer\"). bias_g is printed without a unit; the simulator reads deg/s.\n",
        args.seed
    );
    table(out, "S_g", "bias_g", &cols, 4);
    bullets(out, &lines);
    let _ = writeln!(
        out,
        "- **S_g,x 1.1785 for a true 1.76 cannot come from the method as written.** Eq. 5.23 puts S_g outside the rotation, S_g R(t) (m(t-1) + bias_g), with R(t) built from the raw rate, so the filter's fixed point is S_g = R_true R(t)^-1, near I whatever the gyro's scale (run here: S_g,x = {thesis_sx:.4}); no gyro scale reaches S_g,x through it. The other printed entries agree with the truth to 0.001, which the formulation cannot give either (run here its S_g stays near I: max entry error {thesis_err:.3}).\n\
- **bias_g is not a rate in Eq. 5.23:** it is added to the magnetometer vector, so the EKF's bias is in uT and cannot be compared with the truth's deg/s; the printed bias_g,y has the opposite sign of the truth (+1.0556 for -1.1).\n"
    );
}

/// 6.3.3: the accelerometer, six still poses, 20 dB; 1000 Hz so that a pose mean reaches the 1e-3 the
/// entries need (the thesis does not print its rate), the gyro at datasheet noise and calibrated.
fn accel_633(out: &mut String, args: &Args, e: &AccelExperiment) {
    let truth = e.truth;
    let mut cols = truth_and_printed("truth (T, 6.3.3)", &truth, 1.0, &printed_632());
    let mut lines = Vec::new();
    let gauge = |t: &Matrix3<f64>| align(t, &truth.t);
    let pso_line = |what: &'static str| {
        move |r: &Estimate| {
            format!(
                "{what}: {} iterations, {:.2} s, T T^T error {:.3} %, bias max error {:.3} m/s^2",
                r.passes,
                secs(r),
                100.0 * ttt_error(&r.model.t, &truth.t),
                (r.model.bias - truth.bias).amax()
            )
        }
    };
    method_column(
        &mut cols,
        &mut lines,
        "thesis PSO, 6 poses",
        &e.thesis_six,
        gauge,
        1.0,
        pso_line("thesis PSO on 6 poses"),
    );
    method_column(&mut cols, &mut lines, "thesis PSO, 12 poses", &e.thesis_twelve, gauge, 1.0, pso_line("thesis PSO (1000 particles, 12 parameters within +-2, x0 = identity / zero) on 12 poses"));
    method_column(
        &mut cols,
        &mut lines,
        "improved gyro-aided, 6 poses",
        &e.improved,
        |t| *t,
        1.0,
        |r| {
            format!(
            "improved gyro-aided (Eq. 5.30's T_a^g, the calibrated gyro links the 6 poses; linear least squares then LM): {} iterations, {:.2} s, T max entry error {:.5}, bias max error {:.4} m/s^2",
            r.passes,
            secs(r),
            (r.model.t - truth.t).amax(),
            (r.model.bias - truth.bias).amax()
        )
        },
    );
    let _ = writeln!(out, "## 6.3.3 Accelerometer\n");
    let _ = writeln!(
        out,
        "Preset `thesis633`, seed {}: six still poses of 4 s at 1000 Hz (4000 samples per pose mean), 20 dB SNR on the accelerometer, the gyrometer at datasheet noise and taken as calibrated. bias_a in m/s^2. The thesis PSO on 12 poses is run because its norm cost needs 9 or more.\n",
        args.seed
    );
    table(out, "T", "bias_a", &cols, 4);
    bullets(out, &lines);
    let _ = writeln!(
        out,
        "- **6.3.3's printed result is 6.3.2's table digit for digit** (T = the printed S_g, bias_a = the printed bias_g, including 1.1785 for 1.76): it cannot be an independent result of the accelerometer run.\n\
- **The PSO bounds of +-2 exclude the truth:** bias_a,x = 2.5 and bias_a,z = -3.1 lie outside the search box of 6.3.3, so the method as written cannot reach them (its estimates stop at the bound).\n\
- **Six poses do not determine the norm cost:** each pose gives one equation |K (E[a_m] - bias_a)| = g, and only 9 of the 12 parameters are observable (a rotation of K changes no norm), so 6 poses leave it under-determined{}. The gyro-aided form (three equations per pose) is what makes six poses enough.\n",
        match &e.thesis_six {
            Err(why) => format!(" (here: \"{why}\")"),
            Ok(_) => String::new(),
        }
    );
}

/// 6.4: distance from calibrated sensors, gravity removed and integrated twice (the thesis pipeline), against the
/// zero-velocity filter, on a simulated 1 m stop-and-go (3 legs).
fn distance_64(out: &mut String, args: &Args, e: &DistanceExperiment) -> Result<(), String> {
    let _ = writeln!(out, "## 6.4 Distance\n");
    let _ = writeln!(
        out,
        "Stop-and-go along x, 3 legs of 1 m with stops (seed {}), 200 Hz, hand-held settings of `track`, sensors already calibrated (6.4: \"the accelerometer and the gyrometer are calibrated\"). The thesis prints figures only (6.10-6.12: \"perfectly matched\"), no numbers. Position in m at the end and the largest error over the run.\n",
        args.seed
    );
    let _ = writeln!(
        out,
        "| noise | entry | truth | thesis printed | thesis pipeline (gravity removal, double integration) | improved (zero-velocity filter) |\n|---|---|---:|---|---:|---:|"
    );
    let mut lines = Vec::new();
    let mut thesis_err = Vec::new();
    let mut duration_s = 0.0;
    for (label, run) in ["none", "datasheet"].into_iter().zip(&e.runs) {
        let end = *run.sim.truth.position_m.last().ok_or("empty stop-and-go")?;
        duration_s = run.sim.recording.t_s.last().copied().unwrap_or(0.0);
        let mut cells: Vec<(Vector3<f64>, f64)> = Vec::new();
        for (method, tracked) in [
            (TrackMethod::Thesis, &run.thesis),
            (TrackMethod::Zupt, &run.zupt),
        ] {
            let tr = tracked.as_ref().map_err(|why| why.clone())?;
            lines.push(format!(
                "{label} noise, {}: one pass over {} samples, {:.3} s",
                method.as_str(),
                run.sim.recording.len(),
                tr.elapsed_s.unwrap_or(f64::NAN)
            ));
            cells.push((
                *tr.position_m.last().unwrap_or(&Vector3::zeros()),
                tr.max_error_m,
            ));
        }
        thesis_err.push(cells[0].1);
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            let _ = writeln!(
                out,
                "| {label} | end {axis} | {:.3} | matched (figures) | {:.3} | {:.3} |",
                end[i], cells[0].0[i], cells[1].0[i]
            );
        }
        let _ = writeln!(
            out,
            "| {label} | largest error | 0 | - | {:.3} | {:.3} |",
            cells[0].1, cells[1].1
        );
    }
    out.push('\n');
    for l in lines {
        let _ = writeln!(out, "- {l}");
    }
    let _ = writeln!(
        out,
        "\n- The thesis's \"perfectly matched\" holds noise-free only ({:.0} mm at worst here, the small-angle rotation of Eq. 3.21 leaking gravity): with the MPU-9250's datasheet noise the double integration is {:.0} mm off within {:.1} s and drifts without bound (its own chapter 7), which the zero-velocity updates stop.\n",
        1e3 * thesis_err[0],
        1e3 * thesis_err[1],
        duration_s
    );
    Ok(())
}

/// The whole document: the runs are the core's (`thesis_experiments`), timed by this process's clock.
pub fn document(args: &Args) -> Result<String, String> {
    let clock = Wall(Instant::now());
    let o = ExperimentOptions {
        seed: args.seed,
        mag_passes: args.mag_passes,
        gyro_passes: args.gyro_passes,
        mag_printed_start: true,
    };
    let e = thesis_experiments(&o, &mut Silent, &clock).map_err(|e| e.to_string())?;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Thesis chapter 6 reproduced, entry by entry\n\n\
Written by `imu-lab reproduce --out docs/thesis-reproduction.md` (crates/imu-cli/src/reproduce.rs); do not edit by hand. \
Each table: the truth the simulator used, the value the thesis prints, the thesis's method as written run here, and the improved method. \
Matrices known only up to a rotation are shown in the gauge closest to the truth (orthogonal Procrustes); their gauge-free error is given under the table.\n"
    );
    mag_631(&mut out, args, &e.mag)?;
    gyro_632(&mut out, args, &e.gyro);
    accel_633(&mut out, args, &e.accel);
    distance_64(&mut out, args, &e.distance)?;
    let _ = writeln!(
        out,
        "Whole run: {:.1} s (release build, this machine).",
        clock.0.elapsed().as_secs_f64()
    );
    Ok(out)
}

pub fn run(args: Args) -> Result<(), String> {
    let text = document(&args)?;
    std::fs::write(&args.out, &text)
        .map_err(|e| format!("cannot write {}: {e}", args.out.display()))?;
    println!(
        "wrote {} ({} lines)",
        args.out.display(),
        text.lines().count()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_method_gives_its_column_and_line_or_the_reason_it_failed() {
        let (mut cols, mut lines) = (Vec::new(), Vec::new());
        let ok: Run = Ok(Estimate {
            model: SensorModel {
                t: Matrix3::identity() * 2.0,
                bias: Vector3::new(0.1, 0.2, 0.3),
            },
            passes: 7,
            residual_rms: None,
            elapsed_s: Some(1.5),
        });
        let half = |t: &Matrix3<f64>| t * 0.5;
        method_column(&mut cols, &mut lines, "ok", &ok, half, 10.0, |r| {
            format!("{} passes, {:.1} s", r.passes, secs(r))
        });
        let bad: Run = Err("too few poses".into());
        method_column(&mut cols, &mut lines, "bad", &bad, half, 1.0, |_| {
            "a failed run has no line".into()
        });
        assert_eq!(lines, ["7 passes, 1.5 s"]);
        let mut out = String::new();
        table(&mut out, "T", "b", &cols, 1);
        assert!(out.contains("| T,x | 1.0 | - |"), "{out}");
        assert!(out.contains("| b,z | 3.0 | - |"), "{out}");
        assert!(out.contains("*bad*: too few poses"), "{out}");
    }

    #[test]
    fn table_has_twelve_entries_and_says_why_a_column_failed() {
        let mut out = String::new();
        let cols = [
            column("a", &Matrix3::identity(), &Vector3::new(1.0, 2.0, 3.0), 1.0),
            failed("b", "too few poses".into()),
        ];
        table(&mut out, "K", "bias", &cols, 2);
        assert!(out.contains("| K,xy | 0.00 | - |"), "{out}");
        assert!(out.contains("| bias,z | 3.00 | - |"), "{out}");
        assert!(out.contains("*b*: too few poses"), "{out}");
    }
}
