//! `imu-lab convert IN --out rec.csv`: any supported recording (imu-lab CSV, imucal, x-io, PyShoe, imu_tk,
//! MotionCal) to the canonical recording CSV. The source and the importer's notes go in `#` comment lines
//! at the top of the output: `# source: x-io NGIMU file` (`io::provenance::imported_source`; an imu-lab CSV's
//! own source line is kept), so the copy declares the original's gyro sample convention
//! (`io::provenance::declared_gyro_stamp`) and `imu-lab track` reads it as it reads the original.

use clap::Args as ClapArgs;
use imu_core::io::import::{self, imu_tk, motioncal, Format, Imported};
use imu_core::io::provenance::imported_source;
use imu_core::io::recording_csv::write_csv;
use std::path::PathBuf;

/// Convert a recording from another tool to imu-lab's recording CSV (SI units).
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The file to convert (format recognised from its first line; imu_tk files by acc/gyr/mag in the name).
    pub input: PathBuf,
    /// Where to write the recording CSV.
    #[arg(long)]
    pub out: PathBuf,
    /// MotionCal logs carry no time: the rate their Raw: lines were sent at, Hz.
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// imu_tk: which sensor the file holds (acc, gyr or mag), when the name does not say.
    #[arg(long)]
    pub sensor: Option<String>,
    /// imu_tk: unit of the time column: s, ms, us or ns.
    #[arg(long, default_value = "s")]
    pub time_unit: String,
    /// imu_tk: SI value = (value - offset) x scale.
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// imu_tk: subtracted before scaling (e.g. 32768 for unsigned raw counts).
    #[arg(long, default_value_t = 0.0)]
    pub offset: f64,
}

fn sensor_arg(s: &str) -> Result<imu_tk::ImuTkSensor, String> {
    match s {
        "acc" | "accelerometer" => Ok(imu_tk::ImuTkSensor::Accelerometer),
        "gyr" | "gyro" | "gyrometer" => Ok(imu_tk::ImuTkSensor::Gyrometer),
        "mag" | "magnetometer" => Ok(imu_tk::ImuTkSensor::Magnetometer),
        other => Err(format!(
            "--sensor {other} is not a sensor: use acc, gyr or mag"
        )),
    }
}

fn time_unit(s: &str) -> Result<f64, String> {
    match s {
        "s" => Ok(1.0),
        "ms" => Ok(1e-3),
        "us" => Ok(1e-6),
        "ns" => Ok(1e-9),
        other => Err(format!(
            "--time-unit {other} is not a unit: use s, ms, us or ns"
        )),
    }
}

/// Imports `bytes` named `name` with the command's options.
pub fn import_with(args: &Args, name: &str, bytes: &[u8]) -> Result<Imported, String> {
    let text = import::as_text(bytes).map_err(|e| e.to_string());
    let imu_tk_opts = |sensor| -> Result<imu_tk::ImuTkOptions, String> {
        Ok(imu_tk::ImuTkOptions {
            sensor,
            time_unit_s: time_unit(&args.time_unit)?,
            offset: args.offset,
            scale: args.scale,
        })
    };
    if let Some(s) = &args.sensor {
        let opts = imu_tk_opts(sensor_arg(s)?)?;
        let f = imu_tk::read(text?, &opts).map_err(|e| e.to_string())?;
        return Ok(Imported {
            recording: f.recording,
            format: Format::ImuTk(opts.sensor),
            notes: f.notes,
            truth: None,
        });
    }
    if let Ok(t) = text {
        if motioncal::looks_like(t) {
            let rate = args.rate_hz.unwrap_or(motioncal::DEFAULT_RATE_HZ);
            let log = motioncal::read_at(t, rate).map_err(|e| e.to_string())?;
            return Ok(Imported {
                recording: log.recording,
                format: Format::MotionCal,
                notes: log.notes,
                truth: None,
            });
        }
        let first = t
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty() && !l.starts_with('#'));
        if first.is_some_and(imu_tk::looks_like) {
            if let Some(sensor) = imu_tk::ImuTkSensor::from_file_name(name) {
                let f = imu_tk::read(t, &imu_tk_opts(sensor)?).map_err(|e| e.to_string())?;
                return Ok(Imported {
                    recording: f.recording,
                    format: Format::ImuTk(sensor),
                    notes: f.notes,
                    truth: None,
                });
            }
        }
    }
    import::import_any(name, bytes).map_err(|e| {
        if matches!(e, import::ImportError::Invalid(ref m) if m.contains("acc, gyr or mag")) {
            format!("{e} (or pass --sensor acc|gyr|mag)")
        } else {
            e.to_string()
        }
    })
}

pub fn run(args: Args) -> Result<(), String> {
    let bytes = std::fs::read(&args.input)
        .map_err(|e| format!("cannot read {}: {e}", args.input.display()))?;
    let name = args.input.to_string_lossy().to_string();
    let imported = import_with(&args, &name, &bytes)?;
    let rec = &imported.recording;
    let mut out = format!(
        "# imported by imu-lab convert from {} ({})\n",
        args.input
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default(),
        imported.format.name()
    );
    out.push_str(&format!(
        "# source: {}\n",
        imported_source(imported.format, &bytes).replace('\n', " ")
    ));
    for note in &imported.notes {
        out.push_str(&format!("# {}\n", note.replace('\n', " ")));
    }
    out.push_str(&write_csv(rec));
    std::fs::write(&args.out, out)
        .map_err(|e| format!("cannot write {}: {e}", args.out.display()))?;
    let sensors: Vec<&str> = [
        (rec.acc.is_some(), "acc"),
        (rec.gyr.is_some(), "gyr"),
        (rec.mag.is_some(), "mag"),
        (rec.temp_c.is_some(), "temp"),
    ]
    .into_iter()
    .filter_map(|(p, n)| p.then_some(n))
    .collect();
    println!(
        "{}: {} samples, {:.1} Hz, {:.2} s, sensors {} -> {}",
        imported.format.name(),
        rec.len(),
        rec.sample_rate_hz().unwrap_or(0.0),
        rec.t_s.last().copied().unwrap_or(0.0) - rec.t_s.first().copied().unwrap_or(0.0),
        sensors.join("+"),
        args.out.display()
    );
    for note in &imported.notes {
        println!("  note: {note}");
    }
    Ok(())
}
