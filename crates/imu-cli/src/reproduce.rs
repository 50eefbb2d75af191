//! `imu-lab reproduce --out docs/thesis-reproduction.md`: chapter 6 of the thesis (6.3.1, 6.3.2, 6.3.3, 6.4)
//! run here on the simulator's thesis presets, one table per experiment: every entry of K / S_g / T and bias as
//! (truth, thesis printed, thesis method run here, improved method), with passes and time. Where the method as
//! written cannot give the printed value, the table says so and why, in one line each.
//!
//! Matrices known only up to a rotation (the magnetometer's T_c = K^-1, the thesis PSO's norm-only T_a) are
//! shown in the gauge closest to the truth (orthogonal Procrustes: T_est Q, Q the rotation minimising
//! |T_est Q - T_true|); their gauge-free error is given beside (K^T K or T T^T).

use clap::Args as ClapArgs;
use imu_core::calibration::accel_calibration::{
    calibrate_accelerometer, AccelOptions, Formulation,
};
use imu_core::calibration::gyro_calibration::{calibrate_gyrometer, GyroOptions};
use imu_core::calibration::mag_calibration::{
    calibrate_magnetometer, printed_start_distance_ut, MagOptions,
};
use imu_core::calibration::mag_ekf::MagEkfStart;
use imu_core::calibration::{CalibrationMeta, Method, SensorCalibration, SensorKind};
use imu_core::navigation::position::{track, TrackMethod, TrackOptions};
use imu_core::simulation::{simulate, Distortions, Noise, Scenario, SimConfig, Simulated};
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

/// 6.3.1's printed estimate K_est and bias_m (uT).
fn printed_631() -> (Matrix3<f64>, Vector3<f64>) {
    (
        Matrix3::new(
            1.389, 0.014, -0.048, 0.015, 0.985, -0.094, 0.041, -0.028, 0.832,
        ),
        Vector3::new(-21.658, 10.859, -49.891),
    )
}

/// 6.3.2's printed S_g and bias_g (no unit printed), which 6.3.3 prints again as T and bias_a.
fn printed_632() -> (Matrix3<f64>, Vector3<f64>) {
    (
        Matrix3::new(
            1.1785, 0.0091, -0.0404, -0.091, 0.9824, 0.0894, 0.3996, 0.0297, 0.7129,
        ),
        Vector3::new(2.4952, 1.0556, -3.1352),
    )
}

/// T_est Q with Q the rotation closest to aligning T_est with `truth` (orthogonal Procrustes).
fn align(t_est: &Matrix3<f64>, truth: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = (t_est.transpose() * truth).svd(true, true);
    let (Some(mut u), Some(v_t)) = (svd.u, svd.v_t) else {
        return *t_est;
    };
    if (u * v_t).determinant() < 0.0 {
        let c = -u.column(2);
        u.set_column(2, &c);
    }
    t_est * (u * v_t)
}

/// Relative Frobenius error of T^-T T^-1 (= K^T K), the gauge-free magnetometer error.
fn ktk_error(t: &Matrix3<f64>, truth: &Matrix3<f64>) -> f64 {
    let ktk = |t: &Matrix3<f64>| {
        let k = t.try_inverse().unwrap_or_else(Matrix3::zeros);
        k.transpose() * k
    };
    (ktk(t) - ktk(truth)).norm() / ktk(truth).norm()
}

/// Relative Frobenius error of T T^T, the gauge-free error of a norm-only fit.
fn ttt_error(t: &Matrix3<f64>, truth: &Matrix3<f64>) -> f64 {
    (t * t.transpose() - truth * truth.transpose()).norm() / (truth * truth.transpose()).norm()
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

fn secs(t: Instant) -> f64 {
    t.elapsed().as_secs_f64()
}

fn preset(scenario: Scenario, seed: u64) -> Result<Simulated, String> {
    simulate(&SimConfig::preset(scenario, seed)).map_err(|e| e.to_string())
}

/// 6.3.1: the magnetometer, 20000 tumbling samples, 20 dB.
fn mag_631(out: &mut String, args: &Args) -> Result<(), String> {
    let sim = preset(Scenario::Thesis631, args.seed)?;
    let mag = sim
        .recording
        .mag
        .clone()
        .ok_or("the 6.3.1 preset has no magnetometer")?;
    let truth = sim.truth.distortions.mag;
    let (printed_k, printed_b) = printed_631();
    let mut cols = vec![
        column("truth (K, 6.3.1)", &truth.t, &truth.bias, 1.0),
        column("thesis printed", &printed_k, &printed_b, 1.0),
    ];
    let mut notes = Vec::new();
    let mut lines = Vec::new();
    for (name, start) in [
        ("thesis EKF, centroid start", MagEkfStart::Centroid),
        ("thesis EKF, start as printed", MagEkfStart::AsPrinted),
    ] {
        let o = MagOptions {
            method: Method::Thesis,
            max_passes: args.mag_passes,
            ekf_start: start,
            ..MagOptions::default()
        };
        let t0 = Instant::now();
        match calibrate_magnetometer(&mag, &o, &mut Silent) {
            Ok(r) => {
                let m = r.calibration.model;
                lines.push(format!(
                    "{name}: {} passes, {:.2} s, K^T K error {:.2} %, bias error {:.3} uT (max entry)",
                    r.passes,
                    secs(t0),
                    100.0 * ktk_error(&m.t, &truth.t),
                    (m.bias - truth.bias).amax()
                ));
                cols.push(column(name, &align(&m.t, &truth.t), &m.bias, 1.0));
            }
            Err(e) => cols.push(failed(name, e.to_string())),
        }
    }
    let t0 = Instant::now();
    match calibrate_magnetometer(&mag, &MagOptions::default(), &mut Silent) {
        Ok(r) => {
            let m = r.calibration.model;
            lines.push(format!(
                "improved (adjusted least-squares ellipsoid): {} passes, {:.3} s, K^T K error {:.3} %, bias error {:.3} uT (max entry)",
                r.passes,
                secs(t0),
                100.0 * ktk_error(&m.t, &truth.t),
                (m.bias - truth.bias).amax()
            ));
            cols.push(column(
                "improved (ALS)",
                &align(&m.t, &truth.t),
                &m.bias,
                1.0,
            ));
        }
        Err(e) => cols.push(failed("improved (ALS)", e.to_string())),
    }
    let d = printed_start_distance_ut(&mag, 52.0854).map_err(|e| e.to_string())?;
    notes.push(format!(
        "**The printed start cannot converge on this distortion.** x0 of 6.3.1 has zero bias, but the origin lies outside the data ellipsoid (|K (0 - bias_m)| = {d:.1} uT > B = 52.09 uT), so the EKF slides to the degenerate big-sphere solution (K shrinks, the bias runs away). Started at the data centroid with K0 scaled to the field, everything else as printed (R = 1e6, Q = 1e-8 I, M0 = 1e-4 I), it converges."
    ));
    notes.push(
        "The simulator applies the printed K as the distortion T_c (6.3.1: K \"is used to simulate\"); the thesis's K_est is close to K, so it too compares the estimate of the simulating matrix with it. The estimates shown are T_c = K_EKF^-1 in the gauge closest to the truth (K is known only up to a rotation); the gauge-free error is K^T K.".into(),
    );
    let _ = writeln!(out, "## 6.3.1 Magnetometer\n");
    let _ = writeln!(
        out,
        "Preset `thesis631`, seed {}: 20000 tumbling samples at 200 Hz, 20 dB SNR, field 52.0854 uT. Bias in uT.\n",
        args.seed
    );
    table(out, "K", "bias_m", &cols, 3);
    for l in lines {
        let _ = writeln!(out, "- {l}");
    }
    out.push('\n');
    for n in notes {
        let _ = writeln!(out, "- {n}");
    }
    out.push('\n');
    Ok(())
}

/// 6.3.2: the gyrometer against the calibrated magnetometer, 20000 rotation samples, 20 dB.
fn gyro_632(out: &mut String, args: &Args) -> Result<(), String> {
    let sim = preset(Scenario::Thesis632, args.seed)?;
    let truth = sim.truth.distortions.gyr;
    let mag = SensorCalibration::new(
        SensorKind::Magnetometer,
        sim.truth.distortions.mag,
        CalibrationMeta::default(),
    );
    let deg = 180.0 / std::f64::consts::PI;
    let (printed_s, printed_b) = printed_632();
    let mut cols = vec![
        column("truth (S_g, 6.3.2; bias deg/s)", &truth.t, &truth.bias, deg),
        column("thesis printed", &printed_s, &printed_b, 1.0),
    ];
    let mut lines = Vec::new();
    let mut thesis_sx = f64::NAN;
    let mut thesis_err = f64::NAN;
    let mut o = GyroOptions {
        method: Method::Thesis,
        ..GyroOptions::default()
    };
    o.ekf.passes = args.gyro_passes;
    let t0 = Instant::now();
    match calibrate_gyrometer(&sim.recording, Some(&mag), None, &o, &mut Silent) {
        Ok(r) => {
            let m = r.calibration.model;
            thesis_sx = m.t[(0, 0)];
            thesis_err = (m.t - truth.t).amax();
            lines.push(format!(
                "thesis EKF (Eq. 5.21-5.27, R = 1e8 I3, Q = 1e-10 I12): {} passes, {:.2} s, S_g max entry error {:.4}, residual {:.3} uT",
                r.passes,
                secs(t0),
                (m.t - truth.t).amax(),
                r.residual_rms
            ));
            cols.push(column("thesis EKF (bias uT)", &m.t, &m.bias, 1.0));
        }
        Err(e) => cols.push(failed("thesis EKF", e.to_string())),
    }
    let t0 = Instant::now();
    match calibrate_gyrometer(
        &sim.recording,
        Some(&mag),
        None,
        &GyroOptions::default(),
        &mut Silent,
    ) {
        Ok(r) => {
            let m = r.calibration.model;
            lines.push(format!(
                "improved (calibrated rate rotates the magnetometer, Levenberg-Marquardt): {} iterations, {:.2} s, T_g max entry error {:.5}, bias max error {:.5} deg/s",
                r.passes,
                secs(t0),
                (m.t - truth.t).amax(),
                (m.bias - truth.bias).amax() * deg
            ));
            cols.push(column("improved (bias deg/s)", &m.t, &m.bias, deg));
        }
        Err(e) => cols.push(failed("improved", e.to_string())),
    }
    let _ = writeln!(out, "## 6.3.2 Gyrometer\n");
    let _ = writeln!(
        out,
        "Preset `thesis632`, seed {}: 20000 samples of rotations about every axis at 200 Hz, 20 dB SNR; the magnetometer taken as calibrated with its true model (the thesis uses \"the calibrated magnetometer\"). bias_g is printed without a unit; the simulator reads deg/s.\n",
        args.seed
    );
    table(out, "S_g", "bias_g", &cols, 4);
    for l in lines {
        let _ = writeln!(out, "- {l}");
    }
    out.push('\n');
    let _ = writeln!(
        out,
        "- **S_g,x 1.1785 for a true 1.76 cannot come from the method as written.** Eq. 5.23 puts S_g outside the rotation, S_g R(t) (m(t-1) + bias_g), with R(t) built from the raw rate, so the filter's fixed point is S_g = R_true R(t)^-1, near I whatever the gyro's scale (run here: S_g,x = {thesis_sx:.4}); no gyro scale reaches S_g,x through it. The other printed entries agree with the truth to 0.001, which the formulation cannot give either (run here its S_g stays near I: max entry error {thesis_err:.3}).\n\
- **bias_g is not a rate in Eq. 5.23:** it is added to the magnetometer vector, so the EKF's bias is in uT and cannot be compared with the truth's deg/s; the printed bias_g,y has the opposite sign of the truth (+1.0556 for -1.1).\n"
    );
    Ok(())
}

/// 6.3.3: the accelerometer, six still poses, 20 dB; 1000 Hz so that a pose mean reaches the 1e-3 the
/// entries need (the thesis does not print its rate), the gyro at datasheet noise and calibrated.
fn accel_633(out: &mut String, args: &Args) -> Result<(), String> {
    let poses = |n: usize| -> Result<Simulated, String> {
        let scenario = if n == 6 {
            Scenario::Thesis633
        } else {
            Scenario::StaticPoses { n }
        };
        let mut cfg = SimConfig::preset(scenario, args.seed);
        cfg.distortions = Distortions::thesis();
        cfg.rate_hz = 1000.0;
        cfg.noise = Noise::SnrDb(20.0);
        let mut sim = simulate(&cfg).map_err(|e| e.to_string())?;
        cfg.noise = Noise::Datasheet;
        sim.recording.gyr = simulate(&cfg).map_err(|e| e.to_string())?.recording.gyr;
        Ok(sim)
    };
    let six = poses(6)?;
    let truth = six.truth.distortions.acc;
    let gyro = SensorCalibration::new(
        SensorKind::Gyrometer,
        six.truth.distortions.gyr,
        CalibrationMeta::default(),
    );
    let (printed_t, printed_b) = printed_632();
    let mut cols = vec![
        column("truth (T, 6.3.3)", &truth.t, &truth.bias, 1.0),
        column("thesis printed", &printed_t, &printed_b, 1.0),
    ];
    let mut lines = Vec::new();
    let thesis = AccelOptions {
        method: Method::Thesis,
        ..AccelOptions::default()
    };
    let t0 = Instant::now();
    let six_thesis = calibrate_accelerometer(&six.recording, Some(&gyro), &thesis, &mut Silent);
    let six_refusal = match &six_thesis {
        Ok(_) => None,
        Err(e) => Some(e.to_string()),
    };
    match six_thesis {
        Ok(r) => {
            let m = r.calibration.model;
            lines.push(format!(
                "thesis PSO on 6 poses: {} iterations, {:.2} s, T T^T error {:.3} %, bias max error {:.3} m/s^2",
                r.passes,
                secs(t0),
                100.0 * ttt_error(&m.t, &truth.t),
                (m.bias - truth.bias).amax()
            ));
            cols.push(column(
                "thesis PSO, 6 poses",
                &align(&m.t, &truth.t),
                &m.bias,
                1.0,
            ));
        }
        Err(e) => cols.push(failed("thesis PSO, 6 poses", e.to_string())),
    }
    let twelve = poses(12)?;
    let gyro12 = SensorCalibration::new(
        SensorKind::Gyrometer,
        twelve.truth.distortions.gyr,
        CalibrationMeta::default(),
    );
    let t0 = Instant::now();
    match calibrate_accelerometer(&twelve.recording, Some(&gyro12), &thesis, &mut Silent) {
        Ok(r) => {
            let m = r.calibration.model;
            lines.push(format!(
                "thesis PSO (1000 particles, 12 parameters within +-2, x0 = identity / zero) on 12 poses: {} iterations, {:.2} s, T T^T error {:.3} %, bias max error {:.3} m/s^2",
                r.passes,
                secs(t0),
                100.0 * ttt_error(&m.t, &truth.t),
                (m.bias - truth.bias).amax()
            ));
            cols.push(column(
                "thesis PSO, 12 poses",
                &align(&m.t, &truth.t),
                &m.bias,
                1.0,
            ));
        }
        Err(e) => cols.push(failed("thesis PSO, 12 poses", e.to_string())),
    }
    let improved = AccelOptions {
        formulation: Formulation::GyroAided,
        ..AccelOptions::default()
    };
    let t0 = Instant::now();
    match calibrate_accelerometer(&six.recording, Some(&gyro), &improved, &mut Silent) {
        Ok(r) => {
            let m = r.calibration.model;
            lines.push(format!(
                "improved gyro-aided (Eq. 5.30's T_a^g, the calibrated gyro links the 6 poses; linear least squares then LM): {} iterations, {:.2} s, T max entry error {:.5}, bias max error {:.4} m/s^2",
                r.passes,
                secs(t0),
                (m.t - truth.t).amax(),
                (m.bias - truth.bias).amax()
            ));
            cols.push(column("improved gyro-aided, 6 poses", &m.t, &m.bias, 1.0));
        }
        Err(e) => cols.push(failed("improved gyro-aided", e.to_string())),
    }
    let _ = writeln!(out, "## 6.3.3 Accelerometer\n");
    let _ = writeln!(
        out,
        "Preset `thesis633`, seed {}: six still poses of 4 s at 1000 Hz (4000 samples per pose mean), 20 dB SNR on the accelerometer, the gyrometer at datasheet noise and taken as calibrated. bias_a in m/s^2. The thesis PSO on 12 poses is run because its norm cost needs 9 or more.\n",
        args.seed
    );
    table(out, "T", "bias_a", &cols, 4);
    for l in lines {
        let _ = writeln!(out, "- {l}");
    }
    out.push('\n');
    let _ = writeln!(
        out,
        "- **6.3.3's printed result is 6.3.2's table digit for digit** (T = the printed S_g, bias_a = the printed bias_g, including 1.1785 for 1.76): it cannot be an independent result of the accelerometer run.\n\
- **The PSO bounds of +-2 exclude the truth:** bias_a,x = 2.5 and bias_a,z = -3.1 lie outside the search box of 6.3.3, so the method as written cannot reach them (its estimates stop at the bound).\n\
- **Six poses do not determine the norm cost:** each pose gives one equation |K (E[a_m] - bias_a)| = g, and only 9 of the 12 parameters are observable (a rotation of K changes no norm), so 6 poses leave it under-determined{}. The gyro-aided form (three equations per pose) is what makes six poses enough.\n",
        match six_refusal {
            Some(e) => format!(" (here: \"{e}\")"),
            None => String::new(),
        }
    );
    Ok(())
}

/// 6.4: distance from calibrated sensors, gravity removed and integrated twice (the thesis pipeline), against the
/// zero-velocity filter, on a simulated 1 m stop-and-go (3 legs).
fn distance_64(out: &mut String, args: &Args) -> Result<(), String> {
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
    for (label, noise) in [("none", Noise::None), ("datasheet", Noise::Datasheet)] {
        let sim = simulate(&SimConfig {
            scenario: Scenario::StopAndGo {
                distance_m: 1.0,
                legs: 3,
            },
            noise,
            seed: args.seed,
            ..SimConfig::default()
        })
        .map_err(|e| e.to_string())?;
        let truth = &sim.truth.position_m;
        let end = *truth.last().ok_or("empty stop-and-go")?;
        duration_s = sim.recording.t_s.last().copied().unwrap_or(0.0);
        let mut cells: Vec<(Vector3<f64>, f64)> = Vec::new();
        for method in [TrackMethod::Thesis, TrackMethod::Zupt] {
            let o = TrackOptions {
                method,
                ..TrackOptions::hand_held()
            };
            let t0 = Instant::now();
            let tr = track(&sim.recording, None, &o, &mut Silent).map_err(|e| e.to_string())?;
            let max_err = tr
                .position_m
                .iter()
                .zip(truth)
                .map(|(e, t)| (e - t).norm())
                .fold(0.0, f64::max);
            lines.push(format!(
                "{label} noise, {}: one pass over {} samples, {:.3} s",
                method.as_str(),
                sim.recording.len(),
                secs(t0)
            ));
            cells.push((*tr.position_m.last().unwrap_or(&Vector3::zeros()), max_err));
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

/// The whole document.
pub fn document(args: &Args) -> Result<String, String> {
    let t0 = Instant::now();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Thesis chapter 6 reproduced, entry by entry\n\n\
Written by `imu-lab reproduce --out docs/thesis-reproduction.md` (crates/imu-cli/src/reproduce.rs); do not edit by hand. \
Each table: the truth the simulator used, the value the thesis prints, the thesis's method as written run here, and the improved method. \
Matrices known only up to a rotation are shown in the gauge closest to the truth (orthogonal Procrustes); their gauge-free error is given under the table.\n"
    );
    mag_631(&mut out, args)?;
    gyro_632(&mut out, args)?;
    accel_633(&mut out, args)?;
    distance_64(&mut out, args)?;
    let _ = writeln!(
        out,
        "Whole run: {:.1} s (release build, this machine).",
        secs(t0)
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
    use nalgebra::Rotation3;

    #[test]
    fn procrustes_undoes_a_gauge_rotation() {
        let t = Matrix3::new(1.376, 0.01, -0.04, 0.01, 0.98, -0.09, 0.04, -0.03, 0.8123);
        let q = *Rotation3::from_euler_angles(0.3, -1.1, 2.0).matrix();
        let a = align(&(t * q), &t);
        assert!((a - t).amax() < 1e-12, "{a}");
        // Gauge-free errors ignore the rotation.
        assert!(ktk_error(&(t * q), &t) < 1e-12);
        assert!(ttt_error(&(t * q), &t) < 1e-12);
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
