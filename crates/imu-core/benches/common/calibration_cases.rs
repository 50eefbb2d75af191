//! The calibration benchmark cases, shared by the native bench (`benches/calibration.rs`) and its wasm twin
//! (`tests/wasm_bench.rs`, headless Chromium): for each calibration and method, on simulated data with known
//! truth (20000 samples), the passes to converge, the wall time and the parameter error. Rows are added with
//! `Table::row` (one block per sensor); `run` returns the whole table as text.

use imu_core::calibration::mag_calibration::{calibrate_magnetometer, MagOptions};
use imu_core::calibration::mag_ekf::{calibrate_ekf, MagEkfOptions, MagEkfStart};
use imu_core::simulation::{simulate, Noise, Scenario, SimConfig};
use imu_core::{Method, Silent};
use nalgebra::Matrix3;

struct Table {
    rows: Vec<[String; 7]>,
}

impl Table {
    /// One line: sensor, method, case, samples, passes, native time (ms), error text.
    #[allow(clippy::too_many_arguments)]
    fn row(
        &mut self,
        sensor: &str,
        method: &str,
        case: &str,
        samples: usize,
        passes: usize,
        ms: f64,
        error: String,
    ) {
        self.rows.push([
            sensor.into(),
            method.into(),
            case.into(),
            samples.to_string(),
            passes.to_string(),
            format!("{ms:.2}"),
            error,
        ]);
    }

    fn render(&self, clock: &str) -> String {
        let mut out = String::new();
        let head = [
            "sensor", "method", "case", "samples", "passes", clock, "error",
        ];
        let mut w = head.map(|h| h.len());
        for r in &self.rows {
            for (i, c) in r.iter().enumerate() {
                w[i] = w[i].max(c.len());
            }
        }
        let line = |cells: &[String]| {
            let s: Vec<String> = cells
                .iter()
                .enumerate()
                .map(|(i, c)| format!("{c:<width$}", width = w[i]))
                .collect();
            format!("| {} |\n", s.join(" | "))
        };
        out += &line(&head.map(String::from));
        out += &format!(
            "|{}|\n",
            w.iter()
                .map(|n| "-".repeat(n + 2))
                .collect::<Vec<_>>()
                .join("|")
        );
        for r in &self.rows {
            out += &line(r);
        }
        out
    }
}

#[path = "clock.rs"]
mod clock;
use clock::now_ms;

/// Median wall time of `f` over `reps` runs, ms, and its last result.
fn time<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..reps {
        let t = now_ms();
        last = Some(f());
        times.push(now_ms() - t);
    }
    times.sort_by(|a, b| a.total_cmp(b));
    (times[times.len() / 2], last.expect("reps >= 1"))
}

fn ktk(t: &Matrix3<f64>) -> Matrix3<f64> {
    let k = t.try_inverse().unwrap_or_else(Matrix3::zeros);
    k.transpose() * k
}

fn magnetometer(table: &mut Table) {
    for (case, noise) in [
        ("6.3.1, 20 dB", Noise::SnrDb(20.0)),
        ("6.3.1, datasheet", Noise::Datasheet),
    ] {
        let mut c = SimConfig::preset(Scenario::Thesis631, 1);
        c.noise = noise;
        let sim = simulate(&c).expect("simulates");
        let mag = sim.recording.mag.clone().expect("mag");
        let truth = sim.truth.distortions.mag;
        let options = [
            ("improved (ALS)", MagOptions::default(), 11),
            (
                "improved + 1 GN",
                MagOptions {
                    refine_steps: 1,
                    max_passes: 3,
                    ..MagOptions::default()
                },
                11,
            ),
            (
                "thesis EKF, centroid start",
                MagOptions {
                    method: Method::Thesis,
                    max_passes: 300,
                    ..MagOptions::default()
                },
                1,
            ),
            (
                "thesis EKF, start as printed",
                MagOptions {
                    method: Method::Thesis,
                    max_passes: 300,
                    ekf_start: MagEkfStart::AsPrinted,
                    ..MagOptions::default()
                },
                1,
            ),
        ];
        for (name, o, reps) in options {
            if noise == Noise::Datasheet && o.method == Method::Thesis {
                continue;
            }
            let (ms, r) = time(reps, || calibrate_magnetometer(&mag, &o, &mut Silent));
            match r {
                Ok(r) => {
                    let m = r.calibration.model;
                    let e = (ktk(&m.t) - ktk(&truth.t)).norm() / ktk(&truth.t).norm() * 100.0;
                    let eb = (m.bias - truth.bias).amax();
                    table.row(
                        "magnetometer",
                        name,
                        case,
                        mag.len(),
                        r.passes,
                        ms,
                        format!("K^T K {e:.3} %, bias {eb:.4} uT"),
                    );
                }
                Err(e) => table.row(
                    "magnetometer",
                    name,
                    case,
                    mag.len(),
                    0,
                    ms,
                    format!("failed: {e}"),
                ),
            }
        }
    }
}

/// This process's CPU time (user + system), s, from /proc/self/stat (Linux; `None` elsewhere and in wasm):
/// the wall clock of a loaded 2-core machine overstates a single-threaded run.
fn cpu_time_s() -> Option<f64> {
    #[cfg(target_arch = "wasm32")]
    {
        None
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
        // Fields after the parenthesised command name; utime and stime are fields 14 and 15 (ticks of 1/100 s).
        let rest = stat.rsplit_once(')')?.1;
        let f: Vec<&str> = rest.split_whitespace().collect();
        let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
        Some(ticks / 100.0)
    }
}

/// The thesis magnetometer EKF's speed (issue 11, part 5): exactly 300 passes over the 20000 samples of
/// 6.3.1 at 20 dB (no early stop), the rank-one update. Target: under 1500 ms native, under 3000 ms wasm.
fn magnetometer_ekf_speed(table: &mut Table) {
    let mut c = SimConfig::preset(Scenario::Thesis631, 1);
    c.noise = Noise::SnrDb(20.0);
    let sim = simulate(&c).expect("simulates");
    let mag = sim.recording.mag.clone().expect("mag");
    let truth = sim.truth.distortions.mag;
    let o = MagEkfOptions {
        max_passes: 300,
        tol_k: 0.0,
        tol_bias_ut: 0.0,
        ..MagEkfOptions::default()
    };
    let cpu0 = cpu_time_s();
    let (ms, r) = time(1, || calibrate_ekf(&mag, &o, &mut Silent));
    let cpu = match (cpu0, cpu_time_s()) {
        (Some(a), Some(b)) => format!("CPU {:.0} ms; ", (b - a) * 1e3),
        _ => String::new(),
    };
    let text = match r {
        Ok(r) => {
            let t = r.k.try_inverse().unwrap_or_else(Matrix3::zeros);
            let e = (ktk(&t) - ktk(&truth.t)).norm() / ktk(&truth.t).norm() * 100.0;
            format!(
                "{cpu}K^T K {e:.3} %, bias {:.4} uT; target < 1500 ms native, < 3000 ms wasm",
                (r.bias - truth.bias).amax()
            )
        }
        Err(e) => format!("failed: {e:?}"),
    };
    table.row(
        "magnetometer",
        "thesis EKF, 300 fixed passes (speed)",
        "6.3.1, 20 dB",
        mag.len(),
        300,
        ms,
        text,
    );
}

/// Gyrometer rows (accel-gyro): thesis 6.3.2, 20000 samples; the magnetometer taken as calibrated (its true model).
fn gyrometer(table: &mut Table) {
    use imu_core::calibration::gyro_calibration::{calibrate_gyrometer, GyroOptions, GyroVariant};
    use imu_core::calibration::{CalibrationMeta, SensorCalibration, SensorKind};
    for (case, noise) in [
        ("6.3.2, 20 dB", Noise::SnrDb(20.0)),
        ("6.3.2, datasheet", Noise::Datasheet),
    ] {
        let mut c = SimConfig::preset(Scenario::Thesis632, 1);
        c.noise = noise;
        let sim = simulate(&c).expect("simulates");
        let truth = sim.truth.distortions.gyr;
        let mag = SensorCalibration::new(
            SensorKind::Magnetometer,
            sim.truth.distortions.mag,
            CalibrationMeta::default(),
        );
        let mut thesis = GyroOptions {
            method: Method::Thesis,
            ..GyroOptions::default()
        };
        thesis.ekf.passes = 20;
        let options = [
            ("improved (mag windows, LM)", GyroOptions::default(), 3),
            ("thesis EKF, 20 passes", thesis, 1),
        ];
        for (name, o, reps) in options {
            if noise == Noise::Datasheet && o.method == Method::Thesis {
                continue;
            }
            let (ms, r) = time(reps, || {
                calibrate_gyrometer(&sim.recording, Some(&mag), None, &o, &mut Silent)
            });
            let n = sim.recording.len();
            match r {
                Ok(r) => {
                    let m = r.calibration.model;
                    table.row(
                        "gyrometer",
                        name,
                        case,
                        n,
                        r.passes,
                        ms,
                        format!(
                            "T_g {:.5}, bias {:.6} rad/s (max entry)",
                            (m.t - truth.t).amax(),
                            (m.bias - truth.bias).amax()
                        ),
                    );
                }
                Err(e) => table.row("gyrometer", name, case, n, 0, ms, format!("failed: {e}")),
            }
        }
    }
    let mut c = SimConfig::preset(Scenario::StaticPoses { n: 16 }, 5);
    c.noise = Noise::Datasheet;
    c.distortions = imu_core::simulation::Distortions::thesis();
    let sim = simulate(&c).expect("simulates");
    let acc = SensorCalibration::new(
        SensorKind::Accelerometer,
        sim.truth.distortions.acc,
        CalibrationMeta::default(),
    );
    let o = GyroOptions {
        variant: GyroVariant::Gravity,
        ..GyroOptions::default()
    };
    let (ms, r) = time(3, || {
        calibrate_gyrometer(&sim.recording, None, Some(&acc), &o, &mut Silent)
    });
    let truth = sim.truth.distortions.gyr;
    let n = sim.recording.len();
    match r {
        Ok(r) => table.row(
            "gyrometer",
            "improved (gravity, 16 poses)",
            "thesis S_g, datasheet",
            n,
            r.passes,
            ms,
            format!(
                "T_g {:.5}, bias {:.6} rad/s (max entry)",
                (r.calibration.model.t - truth.t).amax(),
                (r.calibration.model.bias - truth.bias).amax()
            ),
        ),
        Err(e) => table.row(
            "gyrometer",
            "improved (gravity)",
            "datasheet",
            n,
            0,
            ms,
            format!("failed: {e}"),
        ),
    }
}

/// Accelerometer rows (accel-gyro): thesis 6.3.3 T and bias_a, poses at 1000 Hz (4000 samples per pose), 20 dB
/// on the accelerometer, the gyrometer at datasheet noise and taken as calibrated (see tests/thesis_accel.rs).
fn accelerometer(table: &mut Table) {
    use imu_core::calibration::accel_calibration::{
        calibrate_accelerometer, norm_gauge, AccelOptions, Formulation,
    };
    use imu_core::calibration::{CalibrationMeta, SensorCalibration, SensorKind};
    let cases = [
        (
            "6 poses, 20 dB",
            6,
            Noise::SnrDb(20.0),
            Formulation::GyroAided,
            Method::Improved,
        ),
        (
            "6 poses, datasheet",
            6,
            Noise::Datasheet,
            Formulation::GyroAided,
            Method::Improved,
        ),
        (
            "12 poses, 20 dB",
            12,
            Noise::SnrDb(20.0),
            Formulation::NormOnly,
            Method::Improved,
        ),
        (
            "12 poses, datasheet",
            12,
            Noise::Datasheet,
            Formulation::NormOnly,
            Method::Improved,
        ),
        (
            "12 poses, 20 dB",
            12,
            Noise::SnrDb(20.0),
            Formulation::NormOnly,
            Method::Thesis,
        ),
    ];
    for (case, n, noise, formulation, method) in cases {
        let scenario = if n == 6 {
            Scenario::Thesis633
        } else {
            Scenario::StaticPoses { n }
        };
        let mut c = SimConfig::preset(scenario, n as u64);
        c.distortions = imu_core::simulation::Distortions::thesis();
        c.rate_hz = 1000.0;
        c.noise = noise;
        let mut sim = simulate(&c).expect("simulates");
        c.noise = Noise::Datasheet;
        sim.recording.gyr = simulate(&c).expect("simulates").recording.gyr;
        let gyro = SensorCalibration::new(
            SensorKind::Gyrometer,
            sim.truth.distortions.gyr,
            CalibrationMeta::default(),
        );
        let o = AccelOptions {
            method,
            formulation,
            ..AccelOptions::default()
        };
        let name = match (method, formulation) {
            (Method::Thesis, _) => "thesis PSO (12 params, +-2)",
            (_, Formulation::GyroAided) => "improved gyro-aided",
            _ => "improved norm-only PSO + LM",
        };
        let reps = if method == Method::Thesis { 1 } else { 3 };
        let (ms, r) = time(reps, || {
            calibrate_accelerometer(&sim.recording, Some(&gyro), &o, &mut Silent)
        });
        let samples = sim.recording.len();
        let truth = sim.truth.distortions.acc;
        match r {
            Ok(r) => {
                let m = r.calibration.model;
                let t_ref = if formulation == Formulation::NormOnly {
                    norm_gauge(&truth.t).unwrap_or(truth.t)
                } else {
                    truth.t
                };
                table.row(
                    "accelerometer",
                    name,
                    case,
                    samples,
                    r.passes,
                    ms,
                    format!(
                        "T {:.5}{}, bias {:.5} m/s^2 (max entry)",
                        (m.t - t_ref).amax(),
                        if formulation == Formulation::NormOnly {
                            " (gauge-fixed)"
                        } else {
                            ""
                        },
                        (m.bias - truth.bias).amax()
                    ),
                );
            }
            Err(e) => table.row(
                "accelerometer",
                name,
                case,
                samples,
                0,
                ms,
                format!("failed: {e}"),
            ),
        }
    }
}

fn simulation(table: &mut Table) {
    let c = SimConfig::preset(Scenario::Thesis631, 1);
    let (ms, s) = time(11, || simulate(&c));
    let n = s.map(|s| s.recording.len()).unwrap_or(0);
    table.row(
        "simulate",
        "exact",
        "thesis631 preset",
        n,
        1,
        ms,
        "-".into(),
    );
}

/// Runs every case and returns the table; `clock` names the time column ("native ms", "wasm ms").
pub fn run(clock: &str) -> String {
    let mut table = Table { rows: Vec::new() };
    simulation(&mut table);
    magnetometer(&mut table);
    magnetometer_ekf_speed(&mut table);
    gyrometer(&mut table);
    accelerometer(&mut table);
    table.render(clock)
}
