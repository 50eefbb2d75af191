//! What the Position screen computes: the worker's `Track` job for the thesis pipeline (5.2, 5.4) or the
//! ZUPT filter and how its result is read back, and the plain double integration (`dead_reckoning`), which
//! is cheap enough for the page itself. Plain data, tested natively.

use imu_core::calibration::CalibrationSet;
use imu_core::navigation::drift_elimination::HdeOptions;
use imu_core::navigation::magnetic_north::MagneticNorth;
use imu_core::navigation::position::{TrackMethod, TrackOptions};
use imu_core::Recording;
use nalgebra::Vector3;

use super::dead_reckoning::dead_reckon;
use crate::worker::{Job, JobResult, RecordingData};

/// Which algorithm the screen runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algo {
    /// Zero-velocity-aided error-state filter (improved), in the worker.
    Zupt,
    /// The thesis pipeline: gravity removal and double integration (5.2, 5.4), in the worker.
    Thesis,
    /// Plain double integration with the gravity-removed acceleration shown, on the page.
    Plain,
}

impl Algo {
    /// The core's method for the worker's `Track` job; `None` for the plain integration.
    pub fn track_method(self) -> Option<TrackMethod> {
        match self {
            Algo::Zupt => Some(TrackMethod::Zupt),
            Algo::Thesis => Some(TrackMethod::Thesis),
            Algo::Plain => None,
        }
    }

    /// Stable name (the method select's values).
    pub fn as_str(self) -> &'static str {
        match self {
            Algo::Zupt => "zupt",
            Algo::Thesis => "thesis",
            Algo::Plain => "plain",
        }
    }

    /// The algorithm named by `as_str` (ZUPT for anything else).
    pub fn parse(s: &str) -> Algo {
        match s {
            "thesis" => Algo::Thesis,
            "plain" => Algo::Plain,
            _ => Algo::Zupt,
        }
    }
}

/// What the plots show, whatever the algorithm.
#[derive(Debug, Clone, PartialEq)]
pub struct PositionResult {
    /// s.
    pub t_s: Vec<f64>,
    /// World frame (z up), m.
    pub position_m: Vec<Vector3<f64>>,
    /// World frame, m/s.
    pub velocity_mps: Vec<Vector3<f64>>,
    /// Gravity-removed world acceleration (plain double integration only), m/s^2.
    pub acc_world: Option<Vec<Vector3<f64>>>,
    /// One-line summary (the core's `TrackSummary` with its drift budget, or the plain figures).
    pub summary: String,
    /// Path length, m.
    pub distance_m: f64,
    /// Distance of the last position from the first, m.
    pub end_to_start_m: f64,
    /// The stance threshold the track used and why (the ZUPT filter and the thesis pipeline).
    pub threshold_reason: Option<String>,
    /// The sample in the middle of each detected stance (still runs joined across less than a swing,
    /// `Track::footfalls`: one per footfall); empty for the plain integration.
    pub stance_mid: Vec<usize>,
    /// Magnetic north from the start's field, when the filter used the magnetometer.
    pub north: Option<MagneticNorth>,
}

/// Length of a path, m.
pub fn path_length(p: &[Vector3<f64>]) -> f64 {
    p.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

const EMPTY: &str =
    "the recording is empty: record on the Live screen (try the stop-and-go motion), or import a file";

/// The stance threshold box: empty (or "auto") chooses it from the recording; otherwise a positive
/// number (the detector's dimensionless gamma, e.g. 2.5e5) overrides it.
pub fn parse_threshold(text: &str) -> Result<Option<f64>, String> {
    let t = text.trim();
    if t.is_empty() || t.eq_ignore_ascii_case("auto") {
        return Ok(None);
    }
    match t.parse::<f64>() {
        Ok(g) if g.is_finite() && g > 0.0 => Ok(Some(g)),
        _ => Err(format!(
            "the stance threshold '{t}' is not a positive number: type one such as 2.5e5, or leave the box empty to choose it from the recording"
        )),
    }
}

/// What the Position screen's controls chose for a track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackChoices<'a> {
    pub method: TrackMethod,
    /// The board is pushed by hand on a table (else it is foot-mounted).
    pub hand_held: bool,
    /// The stance detector's gamma, an override (`None` chooses it from the recording).
    pub threshold: Option<f64>,
    /// Where the recording came from (`AppState::recording_board`), whose declared gyro sample
    /// convention the filter reads (`provenance::gyro_stamp`: x-io and the firmware board point samples,
    /// PyShoe and the simulated board interval means; a source that does not say, the filter's fallback).
    pub board: &'a str,
    /// Heuristic drift elimination (Borenstein 2009, `imu_core::navigation::drift_elimination`, its
    /// default bands: a straight stride within 10 deg of a building axis pulls heading onto it), off unless
    /// the user ticks it.
    pub hold_heading: bool,
    /// Heading from the magnetometer where its field is clean (`TrackOptions::magnetometer`): `None` as
    /// the core decides (on when the calibration applied has a magnetometer), else the user's tick.
    pub magnetometer: Option<bool>,
}

impl<'a> TrackChoices<'a> {
    /// The filter on a foot-mounted recording from `board`, the threshold from the recording, no heading
    /// hold, the magnetometer as the core decides.
    pub fn zupt(board: &'a str) -> Self {
        TrackChoices {
            method: TrackMethod::Zupt,
            hand_held: false,
            threshold: None,
            board,
            hold_heading: false,
            magnetometer: None,
        }
    }
}

/// The worker job tracking `rec` as `choices` say; the calibration (if any) is applied by the worker first.
pub fn track_job(
    rec: &Recording,
    calibration: Option<CalibrationSet>,
    choices: &TrackChoices,
) -> Result<Job, String> {
    if rec.is_empty() {
        return Err(EMPTY.into());
    }
    let mut options = if choices.hand_held {
        TrackOptions::hand_held()
    } else {
        TrackOptions::default()
    };
    options.method = choices.method;
    if choices.threshold.is_some() {
        options.threshold = choices.threshold;
    }
    options.drift_elimination = choices.hold_heading.then(HdeOptions::default);
    options.magnetometer = choices.magnetometer;
    let options = options
        .declared_by(crate::provenance::gyro_stamp(choices.board))
        .with_full_scale(crate::provenance::gyro_full_scale_rad_s(choices.board));
    Ok(Job::Track {
        recording: RecordingData::from(rec),
        calibration,
        options,
    })
}

/// The error of a failed Compute as shown: a sentence, and when a track is still shown, that it is the one
/// computed before.
pub fn failed_sentence(error: &str, track_kept: bool) -> String {
    let e = error.trim_end();
    let stop = if e.ends_with(['.', '!', '?']) {
        ""
    } else {
        "."
    };
    if track_kept {
        format!("{e}{stop} The track below is the one computed before.")
    } else {
        format!("{e}{stop}")
    }
}

/// The worker's answer to a `Track` job as the screen shows it.
pub fn track_result(result: JobResult) -> Result<PositionResult, String> {
    match result {
        JobResult::Track {
            t_s,
            position_m,
            velocity_mps,
            distance_m,
            end_to_start_m,
            summary,
            threshold,
            footfalls,
            north,
            ..
        } => {
            if position_m.len() != t_s.len() || velocity_mps.len() != t_s.len() {
                return Err(format!(
                    "the worker sent a track with {} times, {} positions and {} velocities; run it again",
                    t_s.len(),
                    position_m.len(),
                    velocity_mps.len()
                ));
            }
            let vecs = |v: Vec<[f64; 3]>| v.into_iter().map(Vector3::from).collect();
            Ok(PositionResult {
                position_m: vecs(position_m),
                velocity_mps: vecs(velocity_mps),
                acc_world: None,
                summary,
                distance_m,
                end_to_start_m,
                threshold_reason: threshold.map(|c| c.reason),
                north,
                stance_mid: footfalls
                    .into_iter()
                    .map(|(start, end)| (start + end) / 2)
                    .filter(|&k| k < t_s.len())
                    .collect(),
                t_s,
            })
        }
        other => Err(format!(
            "the worker answered a track request with something else ({}); reload the page",
            serde_json::to_value(&other)
                .ok()
                .and_then(|v| v.get("kind").and_then(|k| k.as_str()).map(str::to_owned))
                .unwrap_or_else(|| "unknown".into())
        )),
    }
}

/// The plain double integration of `rec` (calibrated by `cal` first), computed on the page.
pub fn plain_result(
    rec: &Recording,
    cal: Option<&CalibrationSet>,
) -> Result<PositionResult, String> {
    if rec.is_empty() {
        return Err(EMPTY.into());
    }
    let rec = match cal {
        Some(c) => c.apply(rec),
        None => rec.clone(),
    };
    let d = dead_reckon(&rec, 1.0).map_err(|e| e.to_string())?;
    let distance_m = path_length(&d.position_m);
    let end_to_start_m = d.position_m.last().map(|p| p.norm()).unwrap_or(0.0);
    Ok(PositionResult {
        summary: format!(
            "plain double integration: distance travelled {distance_m:.3} m, end point {end_to_start_m:.3} m from the start"
        ),
        t_s: d.t_s,
        position_m: d.position_m,
        velocity_mps: d.velocity_mps,
        acc_world: Some(d.acc_world),
        distance_m,
        end_to_start_m,
        threshold_reason: None,
        stance_mid: Vec::new(),
        north: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::worker::run_job;
    use imu_core::simulation::{simulate, Scenario, SimConfig};

    /// A fixture imported as the page imports a file: the recording and the board it says it came from.
    fn fixture(rel: &str) -> (Recording, String) {
        let path = format!("{}/tests/fixtures/{rel}", env!("CARGO_MANIFEST_DIR"));
        let bytes = std::fs::read(&path).unwrap();
        let imported = imu_core::io::import::import_any(&path, &bytes).unwrap();
        let board = crate::provenance::file_source(imported.format, &bytes);
        (imported.recording, board)
    }

    /// The track job `choices` build for `rec` (its options, to check what the controls reached) run
    /// through the worker code, as the screen shows its answer.
    fn job_and_track(rec: &Recording, choices: &TrackChoices) -> (TrackOptions, PositionResult) {
        let job = track_job(rec, None, choices).unwrap();
        let Job::Track { options, .. } = &job else {
            panic!("{job:?}")
        };
        let options = *options;
        let result = track_result(run_job(job, &mut |_: f64, _: &str| true).unwrap()).unwrap();
        (options, result)
    }

    /// The board the simulated pushes come from.
    const SIM: &str = "simulated board (ideal sensors)";

    /// Still, one 0.5 m push along a table, still again (noise-free simulation, 200 Hz).
    fn push() -> Recording {
        simulate(&SimConfig {
            scenario: Scenario::StopAndGo {
                distance_m: 0.5,
                legs: 1,
            },
            ..SimConfig::default()
        })
        .unwrap()
        .recording
    }

    #[test]
    fn a_track_job_round_trips_through_the_worker_code() {
        let rec = push();
        for algo in [Algo::Zupt, Algo::Thesis] {
            let job = track_job(
                &rec,
                None,
                &TrackChoices {
                    method: algo.track_method().unwrap(),
                    hand_held: true,
                    ..TrackChoices::zupt(SIM)
                },
            )
            .unwrap();
            let Job::Track { options, .. } = &job else {
                panic!("{job:?}")
            };
            assert_eq!(options.method, algo.track_method().unwrap());
            // The job crosses postMessage as JSON text: it must survive the trip unchanged.
            let text = serde_json::to_string(&job).unwrap();
            assert_eq!(serde_json::from_str::<Job>(&text).unwrap(), job);
            let mut reports = 0;
            let mut progress = |_: f64, _: &str| {
                reports += 1;
                true
            };
            let r = track_result(run_job(job, &mut progress).unwrap()).unwrap();
            assert!(reports > 0, "{algo:?}: no progress reported");
            assert_eq!(r.t_s.len(), rec.len());
            let end = r.position_m.last().unwrap();
            // The push is 0.5 m; both methods follow a noise-free push within 5 mm.
            assert!((end.norm() - 0.5).abs() < 0.005, "{algo:?}: {end}");
            assert!((r.end_to_start_m - end.norm()).abs() < 1e-9);
            assert!(
                (r.distance_m - 0.5).abs() < 0.02,
                "{algo:?}: {}",
                r.distance_m
            );
            assert!(r.acc_world.is_none() && !r.summary.is_empty());
            // No magnetometer calibration: the screen says heading is unobservable, as the CLI does.
            assert!(
                r.summary.contains("heading: unobservable"),
                "{algo:?}: {}",
                r.summary
            );
        }
    }

    /// The threshold box: empty or "auto" chooses from the recording, a positive number overrides it,
    /// and the override reaches the worker's track (its reason says so and the stances change).
    #[test]
    fn the_threshold_box_overrides_the_recordings_choice() {
        assert_eq!(parse_threshold(""), Ok(None));
        assert_eq!(parse_threshold(" Auto "), Ok(None));
        assert_eq!(parse_threshold("2.5e5"), Ok(Some(2.5e5)));
        for bad in ["-3", "0", "abc", "NaN", "inf"] {
            let e = parse_threshold(bad).unwrap_err();
            assert!(e.contains("leave the box empty"), "{bad}: {e}");
        }
        let rec = push();
        let run_as = |hand_held: bool, threshold: Option<f64>| {
            let job = track_job(
                &rec,
                None,
                &TrackChoices {
                    hand_held,
                    threshold,
                    ..TrackChoices::zupt(SIM)
                },
            )
            .unwrap();
            track_result(run_job(job, &mut |_: f64, _: &str| true).unwrap()).unwrap()
        };
        let run = |threshold: Option<f64>| run_as(false, threshold);
        // The hand mode's fixed threshold is said to be the mode's; a typed one overrides it.
        let hand = run_as(true, None).threshold_reason.unwrap();
        assert!(
            hand.contains("3.000e2") && hand.contains("hand-on-a-table mode"),
            "{hand}"
        );
        let hand = run_as(true, Some(5e4)).threshold_reason.unwrap();
        assert!(
            hand.contains("5.000e4 given by the user (override)"),
            "{hand}"
        );
        let auto = run(None);
        let reason = auto.threshold_reason.clone().unwrap();
        assert!(!reason.contains("override"), "{reason}");
        assert!(!auto.summary.contains("100% still"), "{}", auto.summary);
        // A threshold above every value of the statistic: the whole push counts as one stance.
        let forced = run(Some(1e12));
        let reason = forced.threshold_reason.clone().unwrap();
        assert!(
            reason.contains("1.000e12") && reason.contains("override"),
            "{reason}"
        );
        assert!(
            forced
                .summary
                .contains(" 1 still runs (100% still), 1 stances once"),
            "{}",
            forced.summary
        );
        // One mark per stance for the path plot, in the middle of each.
        assert_eq!(forced.stance_mid, vec![rec.len() / 2]);
        let counted = format!(" {} stances once", auto.stance_mid.len());
        assert!(
            auto.summary.contains(&counted),
            "{counted}: {}",
            auto.summary
        );
    }

    #[test]
    fn empty_recordings_and_wrong_answers_are_sentences() {
        let e = track_job(
            &Recording::default(),
            None,
            &TrackChoices {
                hand_held: true,
                ..TrackChoices::zupt(SIM)
            },
        )
        .unwrap_err();
        assert!(e.contains("recording is empty"), "{e}");
        assert!(plain_result(&Recording::default(), None).is_err());
        let e = track_result(JobResult::Pong { echo: "x".into() }).unwrap_err();
        assert!(e.contains("pong"), "{e}");
        let e = track_result(JobResult::Track {
            t_s: vec![0.0, 1.0],
            position_m: vec![[0.0; 3]],
            velocity_mps: vec![[0.0; 3]; 2],
            stance: vec![true; 2],
            footfalls: vec![(0, 2)],
            distance_m: 0.0,
            end_to_start_m: 0.0,
            summary: String::new(),
            threshold: None,
            north: None,
        })
        .unwrap_err();
        assert!(e.contains("1 positions"), "{e}");
    }

    #[test]
    fn plain_integration_follows_the_push_roughly_and_shows_the_acceleration() {
        let rec = push();
        let r = plain_result(&rec, None).unwrap();
        assert_eq!(r.t_s.len(), r.position_m.len());
        assert_eq!(r.acc_world.as_ref().map(Vec::len), Some(r.t_s.len()));
        // Noise-free: plain integration also ends near 0.5 m (it only drifts with noise and bias).
        let end = r.position_m.last().unwrap();
        assert!((end.norm() - 0.5).abs() < 0.05, "{end}");
        assert_eq!(Algo::parse("plain"), Algo::Plain);
        assert_eq!(Algo::parse(Algo::Thesis.as_str()), Algo::Thesis);
        assert_eq!(Algo::parse("anything"), Algo::Zupt);
        assert_eq!(Algo::Plain.track_method(), None);
    }

    /// The Position screen's track reads the gyro samples as the recording's source declares them: x-io's
    /// short walk, imported ("x-io NGIMU file"), as point samples ends 21 mm from its start (the bench's and
    /// `imu-lab track`'s figure), 40 mm as interval means (a source that does not say); a PyShoe trial's
    /// track is what it was, its declaration being the fallback; the simulated board's job says interval
    /// means, the firmware board's point samples.
    #[test]
    fn the_track_job_reads_the_gyro_as_the_recordings_source_declares() {
        use imu_core::io::gyro_stamp::GyroStamp;
        let stamp = |job: &Job| match job {
            Job::Track { options, .. } => options.gyro_stamp,
            other => panic!("{other:?}"),
        };
        let gap = |job: Job| {
            track_result(run_job(job, &mut |_: f64, _: &str| true).unwrap())
                .unwrap()
                .end_to_start_m
        };
        let (walk, board) = fixture("xio-gait/short_walk.csv");
        assert_eq!(board, "x-io NGIMU file");
        let job = track_job(&walk, None, &TrackChoices::zupt(&board)).unwrap();
        assert_eq!(stamp(&job), Some(GyroStamp::Instant));
        let declared = gap(job);
        let job = track_job(&walk, None, &TrackChoices::zupt("my phone")).unwrap();
        assert_eq!(stamp(&job), None);
        let untold = gap(job);
        assert!((declared - 0.0205).abs() < 0.001, "declared: {declared} m");
        assert!((untold - 0.0396).abs() < 0.001, "untold: {untold} m");

        let (trial, board) = fixture("pyshoe-vicon/2017-11-22-11-48-35.csv");
        let job = track_job(&trial, None, &TrackChoices::zupt(&board)).unwrap();
        assert_eq!(stamp(&job), Some(GyroStamp::IntervalMean));
        let untold = track_job(&trial, None, &TrackChoices::zupt("")).unwrap();
        let (a, b) = (
            track_result(run_job(job, &mut |_: f64, _: &str| true).unwrap()).unwrap(),
            track_result(run_job(untold, &mut |_: f64, _: &str| true).unwrap()).unwrap(),
        );
        assert_eq!(a.position_m, b.position_m, "PyShoe's track moved");

        let rec = push();
        let sim = track_job(
            &rec,
            None,
            &TrackChoices {
                hand_held: true,
                ..TrackChoices::zupt(SIM)
            },
        )
        .unwrap();
        assert_eq!(stamp(&sim), Some(GyroStamp::IntervalMean));
        let fw = crate::provenance::serial_board(&imu_wire::config::Config::default());
        let fw = track_job(
            &rec,
            None,
            &TrackChoices {
                hand_held: true,
                ..TrackChoices::zupt(&fw)
            },
        )
        .unwrap();
        assert_eq!(stamp(&fw), Some(GyroStamp::Instant));
    }
    /// RMS distance of the horizontal path from its best straight line (the principal axis through its
    /// centroid), m.
    fn lateral_rms_m(p: &[Vector3<f64>]) -> f64 {
        let n = p.len() as f64;
        let (cx, cy) = p
            .iter()
            .fold((0.0, 0.0), |(x, y), q| (x + q.x / n, y + q.y / n));
        let (sxx, syy, sxy) = p.iter().fold((0.0, 0.0, 0.0), |(a, b, c), q| {
            let (dx, dy) = (q.x - cx, q.y - cy);
            (a + dx * dx / n, b + dy * dy / n, c + dx * dy / n)
        });
        // The smaller eigenvalue of the 2x2 covariance is the mean squared deviation across the line.
        let minor = 0.5 * (sxx + syy) - (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
        minor.max(0.0).sqrt()
    }

    /// The "hold heading to the building's corridors" tick reaches the worker's track: on x-io's corridor
    /// walk (straightLine, imported as the page imports it) heuristic drift elimination takes building-axis
    /// heading updates, the summary counts them and says heading is held to the first straight stretch's
    /// axes; unticked, the job carries no drift elimination and the summary says nothing of it.
    #[test]
    fn the_heading_hold_tick_turns_drift_elimination_on_in_the_track() {
        let (rec, board) = fixture("xio-gait/straightLine_CalInertialAndMag.csv");
        let run = |hold: bool| {
            let (options, result) = job_and_track(
                &rec,
                &TrackChoices {
                    hold_heading: hold,
                    ..TrackChoices::zupt(&board)
                },
            );
            assert_eq!(options.drift_elimination, hold.then(HdeOptions::default));
            result
        };
        let held = run(true);
        let updates: usize = held
            .summary
            .split(" building-axis heading updates")
            .next()
            .and_then(|s| s.rsplit(' ').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("no update count in {}", held.summary));
        assert!(updates > 0, "{}", held.summary);
        assert!(
            held.summary
                .contains("held to the first straight stretch's axes"),
            "{}",
            held.summary
        );
        let free = run(false);
        assert!(!free.summary.contains("building-axis"), "{}", free.summary);
        // The walk is one straight corridor: held to its axis, the path strays less from its best straight
        // line (0.138 m RMS free, as the README says).
        let (h, f) = (
            lateral_rms_m(&held.position_m),
            lateral_rms_m(&free.position_m),
        );
        assert!(h < f, "lateral RMS held {h:.3} m, free {f:.3} m");
    }

    #[test]
    fn a_failed_compute_says_why_and_that_the_track_shown_is_the_earlier_one() {
        assert_eq!(
            failed_sentence("the threshold 'abc' is not a positive number: type one", true),
            "the threshold 'abc' is not a positive number: type one. The track below is the one computed before."
        );
        assert_eq!(
            failed_sentence("The worker stopped. ", true),
            "The worker stopped. The track below is the one computed before."
        );
        assert_eq!(failed_sentence("no samples", false), "no samples.");
    }

    /// The magnetometer tick reaches the worker's track, and north comes back with it: on x-io's corridor
    /// walk (its CalInertialAndMag magnetometer calibrated by x-io) ticked on, the filter takes heading
    /// updates, a later stance confirms the start's field and the result carries that north (the
    /// summary says its bearing); left to the default without a calibration, the magnetometer is not used
    /// and the result has no north.
    #[test]
    fn the_magnetometer_tick_reaches_the_track_and_north_comes_back() {
        let (rec, board) = fixture("xio-gait/stairsAndCorridor_CalInertialAndMag.csv");
        let run = |magnetometer: Option<bool>| {
            let (options, result) = job_and_track(
                &rec,
                &TrackChoices {
                    magnetometer,
                    ..TrackChoices::zupt(&board)
                },
            );
            assert_eq!(options.magnetometer, magnetometer);
            result
        };
        let on = run(Some(true));
        let north = on.north.expect("the magnetometer was used");
        assert!(north.is_confirmed(), "{}", north.sentence());
        assert!(
            (north.x_bearing_deg() - 305.0).abs() < 1.0,
            "{}",
            north.sentence()
        );
        assert!(
            on.summary
                .contains("magnetic north: the track's x axis points at a bearing of"),
            "{}",
            on.summary
        );
        assert!(
            on.summary.contains("2 magnetometer heading updates"),
            "{}",
            on.summary
        );
        let default = run(None);
        assert_eq!(default.north, None);
        assert!(
            default.summary.contains("0 magnetometer heading updates"),
            "{}",
            default.summary
        );
        assert_eq!(default.position_m.len(), on.position_m.len());
    }
}
