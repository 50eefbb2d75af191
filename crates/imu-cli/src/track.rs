//! `imu-lab track REC --out track.csv [--cal cal.json] [--method thesis|zupt] [--detector shoe|...]`:
//! position from a recording (any format `convert` reads), by the zero-velocity-aided filter (default)
//! or the thesis pipeline, with a summary line and the drift budget. `--level-floor M` sets (0: off) the
//! level-floor height resets of the foot mode. Prints the stances detected and the detector threshold the
//! recording chose, with the reason (`--threshold` overrides it); the track is smoothed forward-backward
//! (RTS) unless `--forward-only`. The gyro samples are read as the recording's source declares them
//! (`io::provenance::declared_gyro_stamp`: x-io and the firmware board point samples, PyShoe and the
//! simulated board interval means; an imu-lab CSV by its `# source:` line), unless `--gyro-stamp` says.
//! `--north-up` writes it with x east and y magnetic north (`Track::turn_north_up`).

use clap::Args as ClapArgs;
use imu_core::calibration::calibration_file::from_json;
use imu_core::io::gyro_stamp::GyroStamp;
use imu_core::io::import::import_any;
use imu_core::io::provenance::{declared_gyro_full_scale_rad_s, declared_gyro_stamp_reason};
use imu_core::math::quadrature::Rule;
use imu_core::navigation::level_floor::LevelFloorOptions;
use imu_core::navigation::position::{track, track_csv, TrackMethod, TrackOptions};
use imu_core::navigation::stance_detector::Detector;
use imu_core::navigation::thesis_pipeline::RotationForm;
use imu_core::Silent;
use std::path::PathBuf;

/// Track the position of the board over a recording.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The recording (imu-lab CSV, x-io, PyShoe, imucal, ...). It should start with the board still.
    pub input: PathBuf,
    /// Where to write the track CSV: t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,stance.
    #[arg(long)]
    pub out: PathBuf,
    /// A calibration file (imu-lab JSON) to apply first.
    #[arg(long)]
    pub cal: Option<PathBuf>,
    /// zupt (zero-velocity-aided filter) or thesis (gravity removal and double integration, 5.4).
    #[arg(long, default_value = "zupt")]
    pub method: String,
    /// Stance detector: shoe, acc-variance or angular-rate.
    #[arg(long, default_value = "shoe")]
    pub detector: String,
    /// Detector threshold gamma (dimensionless), an override; default: chosen from the recording's own
    /// detector statistic (its stance floor), printed with the reason.
    #[arg(long)]
    pub threshold: Option<f64>,
    /// Detector window, samples.
    #[arg(long)]
    pub window: Option<usize>,
    /// The forward filter only (as a live track), no forward-backward (RTS) smoothing.
    #[arg(long)]
    pub forward_only: bool,
    /// Settings for a board moved by hand on a table with stops (thesis 6.6.4) instead of a foot.
    #[arg(long)]
    pub hand: bool,
    /// Thesis method: quadrature (rectangle, midpoint, trapezoid, simpson).
    #[arg(long, default_value = "trapezoid")]
    pub quadrature: String,
    /// Thesis method: use the exact rotation instead of the small-angle matrices of Eq. 3.21.
    #[arg(long)]
    pub exact_rotation: bool,
    /// Heading from the magnetometer where the field is clean (default: when --cal has a magnetometer).
    #[arg(long)]
    pub magnetometer: Option<bool>,
    /// Level-floor height resets (foot mode): stances within this many metres of the previous stance's
    /// height are put back on its floor; 0 turns them off (for ramps, or anything not walked indoors).
    #[arg(long, allow_negative_numbers = true)]
    pub level_floor: Option<f64>,
    /// What a gyro sample stands for, an override: instant (the rate at its time stamp) or interval-mean
    /// (the mean rate over the interval ending there); default: as the recording's source declares it.
    #[arg(long)]
    pub gyro_stamp: Option<String>,
    /// Heuristic drift elimination (Borenstein 2009): straight strides within 10 deg of a building axis
    /// (set by the first straight stretch, and every 90 deg from it) pull heading onto it. Only for walks
    /// along corridors: it bends a walk that is not along dominant directions.
    #[arg(long)]
    pub drift_elimination: bool,
    /// Write the track north-up: x east, y magnetic north (from the start's field, once a later stance
    /// confirmed it; declination not applied). Needs the magnetometer (`--cal` with one, or
    /// `--magnetometer true`).
    #[arg(long)]
    pub north_up: bool,
}

/// `--gyro-stamp`'s value.
fn parse_gyro_stamp(s: &str) -> Result<GyroStamp, String> {
    match s.trim().to_ascii_lowercase().replace('_', "-").as_str() {
        "instant" => Ok(GyroStamp::Instant),
        "interval-mean" => Ok(GyroStamp::IntervalMean),
        _ => Err(format!(
            "--gyro-stamp {s}: say instant (the rate at each time stamp) or interval-mean (the mean rate over the interval ending there)"
        )),
    }
}

/// The sentence saying how the gyro samples were read and why.
fn gyro_stamp_line(stamp: GyroStamp, why: &str) -> String {
    let read = match stamp {
        GyroStamp::Instant => "point samples (the trapezoid between samples)",
        GyroStamp::IntervalMean => "interval means (each the step's rate as it is)",
    };
    format!("gyro samples read as {read}: {why}")
}

/// The options the arguments ask for.
pub fn options(args: &Args) -> Result<TrackOptions, String> {
    let mut o = if args.hand {
        TrackOptions::hand_held()
    } else {
        TrackOptions::default()
    };
    o.method = args.method.parse::<TrackMethod>()?;
    o.detector = args.detector.parse::<Detector>()?;
    if args.threshold.is_some() {
        o.threshold = args.threshold;
    }
    if let Some(w) = args.window {
        if w == 0 {
            return Err("the detector window must be at least 1 sample".into());
        }
        o.window = w;
    }
    if args.forward_only {
        o.smooth = false;
    }
    o.quadrature = args.quadrature.parse::<Rule>()?;
    o.rotation = if args.exact_rotation {
        RotationForm::Exact
    } else {
        RotationForm::SmallAngle
    };
    o.magnetometer = args.magnetometer;
    o.drift_elimination = args.drift_elimination.then(Default::default);
    o.gyro_stamp = args
        .gyro_stamp
        .as_deref()
        .map(parse_gyro_stamp)
        .transpose()?;
    if let Some(step) = args.level_floor {
        if step.is_nan() || step < 0.0 {
            return Err(format!(
                "--level-floor {step}: give a height step in metres (0 turns the floor resets off)"
            ));
        }
        o.level_floor = (step > 0.0).then(|| LevelFloorOptions {
            max_step_m: step,
            ..LevelFloorOptions::default()
        });
    }
    Ok(o)
}

pub fn run(args: Args) -> Result<(), String> {
    let opts = options(&args)?;
    let bytes = std::fs::read(&args.input)
        .map_err(|e| format!("cannot read {}: {e}", args.input.display()))?;
    let imported = import_any(&args.input.to_string_lossy(), &bytes).map_err(|e| e.to_string())?;
    let declared = declared_gyro_stamp_reason(imported.format, &bytes);
    let stamp_line = match (opts.gyro_stamp, declared) {
        (Some(s), _) => gyro_stamp_line(s, "given by --gyro-stamp (override)"),
        (None, Some((s, why))) => {
            gyro_stamp_line(s, &format!("the source declares them so ({why})"))
        }
        (None, None) => gyro_stamp_line(
            GyroStamp::IntervalMean,
            "the source does not say (no declaration: the filter's fallback)",
        ),
    };
    let opts = opts
        .declared_by(declared.map(|(s, _)| s))
        .with_full_scale(declared_gyro_full_scale_rad_s(imported.format, &bytes));
    let cal = match &args.cal {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| format!("cannot read {}: {e}", p.display()))?;
            Some(from_json(&text).map_err(|e| format!("{}: {e}", p.display()))?)
        }
        None => None,
    };
    let mut t =
        track(&imported.recording, cal.as_ref(), &opts, &mut Silent).map_err(|e| e.to_string())?;
    let north_line = if args.north_up {
        let north = t.turn_north_up().map_err(|e| format!("--north-up: {e}"))?;
        Some(format!(
            "written north-up: x east, y magnetic north (the track's own x axis pointed at a bearing of {:.0} deg)",
            north.x_bearing_deg()
        ))
    } else {
        None
    };
    std::fs::write(&args.out, track_csv(&t))
        .map_err(|e| format!("cannot write {}: {e}", args.out.display()))?;
    println!(
        "{}: {} samples ({}), track written to {}",
        args.input.display(),
        t.t_s.len(),
        imported.format.name(),
        args.out.display()
    );
    println!("{stamp_line}");
    if let Some(l) = north_line {
        println!("{l}");
    }
    if let Some(note) = t.summary.heading_note() {
        println!("{note}");
    }
    if let Some(c) = &t.summary.threshold {
        println!(
            "stances: {} detected ({} still runs); {}",
            t.summary.stance_periods, t.summary.stances, c.reason
        );
    }
    println!("{}", t.summary);
    if let Some(truth) = &imported.truth {
        match truth.compare(&t.position_m) {
            Ok(c) => println!("{}", c.sentence()),
            Err(e) => println!("not scored against the file's truth: {e}"),
        }
    }
    Ok(())
}
