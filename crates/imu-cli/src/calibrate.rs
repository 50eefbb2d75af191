//! `imu-lab calibrate mag|gyro|accel|all REC --out cal.json`: runs a calibration on a recording (any format
//! `convert` reads; the canonical recording CSV in SI units), prints its quality metrics and writes the
//! calibration file. `--with prior.json` brings calibrations from an earlier run (the magnetometer's for the
//! gyrometer, the gyrometer's for the accelerometer), and they are kept in the output.
//!
//! The measured values are in the unit the recording's source states (`io::provenance::source_unit`): SI,
//! except an imucal annotated session's raw counts, for which the result lines say "raw counts (unit
//! unknown)" and the calibration file's `measured_unit` says it (docs/calibration-format.md), as the page does.

use clap::{Args as ClapArgs, ValueEnum};
use imu_core::calibration::accel_calibration::{
    calibrate_accelerometer, AccelOptions, Formulation,
};
use imu_core::calibration::calibrate_all::{calibrate_all, AllOptions, ChainOrder};
use imu_core::calibration::calibration_file::{from_json, to_json};
use imu_core::calibration::gyro_calibration::{calibrate_gyrometer, GyroOptions, GyroVariant};
use imu_core::calibration::mag_calibration::{calibrate_magnetometer, MagOptions};
use imu_core::calibration::mag_ekf::MagEkfStart;
use imu_core::calibration::measured_unit::{mark_measured_unit, quality_unit};
use imu_core::calibration::result_check::{failure, mag_noise_pct, MagFit};
use imu_core::calibration::sensor_delay::{DelayOptions, GyroStamp};
use imu_core::calibration::{CalibrationSet, Method, SensorCalibration, SensorKind};
use imu_core::io::import::import_any;
use imu_core::io::provenance::{imported_source, source_unit, RAW_COUNTS};
use imu_core::Silent;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Sensor {
    Mag,
    Gyro,
    Accel,
    All,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    Thesis,
    Improved,
}

/// Where the thesis's magnetometer EKF starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EkfStartArg {
    /// Inside the data: bias at the centroid, K scaled to the field (default).
    Centroid,
    /// 6.3.1 as printed: K = I, zero bias (diverges when the origin lies outside the data).
    AsPrinted,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormulationArg {
    Auto,
    NormOnly,
    GyroAided,
    SixPosition,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OrderArg {
    Auto,
    Thesis,
    AccelFirst,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum VariantArg {
    Magnetometer,
    Gravity,
    StaticBias,
}

/// Calibrate the magnetometer, gyrometer, accelerometer, or all three (accelerometer first when the still poses
/// allow it, else in the thesis's order).
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// Which sensor: mag, gyro, accel or all (in the order of --order).
    pub sensor: Sensor,
    /// The recording (imu-lab recording CSV, or any format `convert` reads).
    pub input: PathBuf,
    /// Where to write the calibration file (JSON).
    #[arg(long)]
    pub out: PathBuf,
    /// thesis (as written in Leporcq 2018) or improved (default).
    #[arg(long, value_enum, default_value = "improved")]
    pub method: MethodArg,
    /// Thesis magnetometer EKF only: its start, centroid (default) or as-printed.
    #[arg(long, value_enum, default_value = "centroid")]
    pub ekf_start: EkfStartArg,
    /// Local magnetic field magnitude, uT (default: Helsinki, 52.0854, as the thesis).
    #[arg(long, default_value_t = 52.0854)]
    pub field_ut: f64,
    /// Local gravity, m/s^2.
    #[arg(long, default_value_t = 9.80665)]
    pub g: f64,
    /// A calibration file from an earlier run whose calibrations this one uses and keeps.
    #[arg(long)]
    pub with: Option<PathBuf>,
    /// Accelerometer formulation.
    #[arg(long, value_enum, default_value = "auto")]
    pub formulation: FormulationArg,
    /// Gyrometer reference for the improved method.
    #[arg(long, value_enum, default_value = "magnetometer")]
    pub variant: VariantArg,
    /// Seed of the accelerometer's particle swarm.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Order of `all`: auto (accelerometer first with 9 or more distinct still poses, else thesis), thesis
    /// (fig. 5.1: mag, gyro, gyro-aided accel) or accel-first (norm-only accel, mag, gyro against gravity).
    #[arg(long, value_enum, default_value = "auto")]
    pub order: OrderArg,
    /// The instant a gyro sample stands for, in the inter-sensor delay: instant (the rate at its time stamp, as a
    /// real sensor) or interval-mean (the mean over the sample interval before it, as the thesis's Eq. 6.1
    /// simulations: `imu-lab simulate` tumble, rotations, static-poses).
    #[arg(long, value_enum, default_value = "instant")]
    pub gyro_stamp: GyroStampArg,
}

/// `--gyro-stamp`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GyroStampArg {
    Instant,
    IntervalMean,
}

/// The result line that says what T and bias are in: SI ("in m/s^2", T dimensionless), or the unit the
/// values were measured in (`measured_unit`) per SI unit.
fn units_line(c: &SensorCalibration) -> String {
    let si = c.kind.unit();
    match c.measured_unit.as_deref() {
        Some(m) if m != si => {
            let per = if m == RAW_COUNTS { "counts" } else { m };
            format!(
                "  measured = T . true + bias: measured in {m}, true in {si} (T in {per} per {si}, bias in {per})"
            )
        }
        _ => format!("  measured = T . true + bias, in {si}"),
    }
}

/// Prints a calibration; `failed`: why it visibly failed (`result_check::failure`), printed first.
fn print_cal(c: &SensorCalibration, failed: Option<String>) {
    let m = &c.model;
    println!("{} ({}):", c.kind.name(), c.meta.method);
    if let Some(why) = failed {
        println!("  FAILED: {why} (kept in the file, but do not trust it)");
    }
    println!("{}", units_line(c));
    for r in 0..3 {
        println!(
            "  T[{r}] = [{:>10.6} {:>10.6} {:>10.6}]   bias[{r}] = {:>12.6}",
            m.t[(r, 0)],
            m.t[(r, 1)],
            m.t[(r, 2)],
            m.bias[r]
        );
    }
    println!(
        "  samples {}, passes {}{}",
        c.meta.samples,
        c.meta.passes,
        if c.meta.notes.is_empty() {
            String::new()
        } else {
            format!(", {}", c.meta.notes)
        }
    );
    for (k, v) in &c.meta.quality {
        match quality_unit(c, k) {
            Some(m) => println!(
                "  {k} = {v:.6} (in {m}, not {}: computed on the measured values)",
                c.kind.unit()
            ),
            None => println!("  {k} = {v:.6}"),
        }
    }
    if let Some(d) = c.delay {
        println!(
            "  lags the gyrometer by {:.2} +- {:.2} ms (removed when the calibration is applied)",
            d.lag_s * 1e3,
            d.std_s * 1e3
        );
    }
}

pub fn run(args: Args) -> Result<(), String> {
    let bytes = std::fs::read(&args.input)
        .map_err(|e| format!("cannot read {}: {e}", args.input.display()))?;
    let imported = import_any(&args.input.to_string_lossy(), &bytes)
        .map_err(|e| format!("{}: {e}", args.input.display()))?;
    let source = imported_source(imported.format, &bytes);
    let rec = imported.recording;
    for (kind, present) in [
        (SensorKind::Accelerometer, rec.acc.is_some()),
        (SensorKind::Gyrometer, rec.gyr.is_some()),
        (SensorKind::Magnetometer, rec.mag.is_some()),
    ] {
        let unit = source_unit(&source, kind);
        if present && unit != kind.unit() {
            println!(
                "{}: the {} is in {unit}, not {} (source: {source})",
                args.input.display(),
                kind.name(),
                kind.unit()
            );
        }
    }
    let prior: Option<CalibrationSet> = match &args.with {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| format!("cannot read {}: {e}", p.display()))?;
            Some(from_json(&text).map_err(|e| format!("{}: {e}", p.display()))?)
        }
        None => None,
    };
    let method = match args.method {
        MethodArg::Thesis => Method::Thesis,
        MethodArg::Improved => Method::Improved,
    };
    let mag_opts = MagOptions {
        method,
        field_ut: args.field_ut,
        ekf_start: match args.ekf_start {
            EkfStartArg::Centroid => MagEkfStart::Centroid,
            EkfStartArg::AsPrinted => MagEkfStart::AsPrinted,
        },
        ..Default::default()
    };
    let gyro_opts = GyroOptions {
        method,
        variant: match args.variant {
            VariantArg::Magnetometer => GyroVariant::Magnetometer,
            VariantArg::Gravity => GyroVariant::Gravity,
            VariantArg::StaticBias => GyroVariant::StaticBias,
        },
        delay: Some(DelayOptions {
            gyro_stamp: match args.gyro_stamp {
                GyroStampArg::Instant => GyroStamp::Instant,
                GyroStampArg::IntervalMean => GyroStamp::IntervalMean,
            },
            ..DelayOptions::default()
        }),
        ..Default::default()
    };
    let accel_opts = AccelOptions {
        method,
        formulation: match args.formulation {
            FormulationArg::Auto => Formulation::Auto,
            FormulationArg::NormOnly => Formulation::NormOnly,
            FormulationArg::GyroAided => Formulation::GyroAided,
            FormulationArg::SixPosition => Formulation::SixPosition,
        },
        g_mps2: args.g,
        seed: args.seed,
        ..Default::default()
    };
    let noise = rec
        .mag
        .as_deref()
        .and_then(|m| mag_noise_pct(m, args.field_ut));
    let failed = |c: &SensorCalibration| {
        failure(
            c.kind,
            method,
            &c.model,
            MagFit::from_quality(&c.meta.quality),
            noise,
        )
    };
    let mut set = prior.clone().unwrap_or_default();
    let fail =
        |what: &str, e: imu_core::CalibrationError| format!("{what} calibration failed: {e}");
    match args.sensor {
        Sensor::Mag => {
            let mag = rec
                .mag
                .as_deref()
                .ok_or("the recording has no magnetometer columns (mag_x, mag_y, mag_z): record with the magnetometer on")?;
            let mut r = calibrate_magnetometer(mag, &mag_opts, &mut Silent)
                .map_err(|e| fail("magnetometer", e))?;
            mark_measured_unit(&mut r.calibration, &source);
            print_cal(&r.calibration, failed(&r.calibration));
            set.set(r.calibration);
        }
        Sensor::Gyro => {
            let mut r = calibrate_gyrometer(
                &rec,
                set.magnetometer.as_ref(),
                set.accelerometer.as_ref(),
                &gyro_opts,
                &mut Silent,
            )
            .map_err(|e| fail("gyrometer", e))?;
            mark_measured_unit(&mut r.calibration, &source);
            print_cal(&r.calibration, failed(&r.calibration));
            set.set(r.calibration);
        }
        Sensor::Accel => {
            let mut r =
                calibrate_accelerometer(&rec, set.gyrometer.as_ref(), &accel_opts, &mut Silent)
                    .map_err(|e| fail("accelerometer", e))?;
            mark_measured_unit(&mut r.calibration, &source);
            println!(
                "{} still poses found, {} formulation",
                r.poses.len(),
                r.formulation.as_str()
            );
            print_cal(&r.calibration, failed(&r.calibration));
            set.set(r.calibration);
        }
        Sensor::All => {
            let opts = AllOptions {
                mag: mag_opts,
                gyro: gyro_opts,
                accel: accel_opts,
                order: match args.order {
                    OrderArg::Auto => ChainOrder::Auto,
                    OrderArg::Thesis => ChainOrder::Thesis,
                    OrderArg::AccelFirst => ChainOrder::AccelFirst,
                },
            };
            let mut r = calibrate_all(&rec, prior.as_ref(), &opts, &mut Silent)
                .map_err(|e| fail("every", e))?;
            // The calibrations solved in this run (not those --with brought) are in the data's unit.
            let mut solved = Vec::new();
            for step in &mut r.steps {
                if let Ok(c) = &mut step.outcome {
                    mark_measured_unit(c, &source);
                    solved.push(c.kind);
                }
            }
            for c in [
                &mut r.set.magnetometer,
                &mut r.set.gyrometer,
                &mut r.set.accelerometer,
            ]
            .into_iter()
            .flatten()
            .filter(|c| solved.contains(&c.kind))
            {
                mark_measured_unit(c, &source);
            }
            println!("order: {}: {}", r.order.as_str(), r.order_reason);
            for (name, c) in [
                ("magnetometer", r.set.magnetometer.as_ref()),
                ("accelerometer", r.set.accelerometer.as_ref()),
            ] {
                match c.and_then(|c| c.delay) {
                    Some(d) => println!(
                        "delay: the {name} lags the gyrometer by {:.2} +- {:.2} ms",
                        d.lag_s * 1e3,
                        d.std_s * 1e3
                    ),
                    None if c.is_some() => println!("delay: the {name}'s lag was not estimated"),
                    None => {}
                }
            }
            for s in &r.steps {
                match &s.outcome {
                    Ok(c) => print_cal(c, failed(c)),
                    Err(e) => println!("{}: skipped: {e}", s.kind.name()),
                }
            }
            set = r.set;
        }
    }
    if set.name.is_empty() {
        set.name = args
            .input
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
    }
    std::fs::write(&args.out, to_json(&set))
        .map_err(|e| format!("cannot write {}: {e}", args.out.display()))?;
    println!("wrote {}", args.out.display());
    Ok(())
}
