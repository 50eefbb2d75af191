//! Position on real recordings (tests/fixtures): PyShoe's Vicon trials (ARMSE against the foot's Vicon
//! track, scored as PyShoe scores: `navigation::pyshoe_score`), x-io's NGIMU loops (end-point distance from the start), x-io's stairs (climb) and straight
//! line (straightness); the thesis pipeline's error on the same data, beside the filter's.

use imu_core::calibration::sensor_delay::GyroStamp;
use imu_core::io::import::{pyshoe, xio, Format};
use imu_core::navigation::position::{track, TrackMethod, TrackOptions};
use imu_core::navigation::pyshoe_score::score;
use imu_core::navigation::stance_detector::{stance_onsets, stance_periods, MIN_SWING_S};
use imu_core::navigation::track_metrics::{climb, end_to_start, straightness};
use imu_core::Silent;

#[path = "../benches/common/pyshoe_trials.rs"]
#[allow(dead_code)]
mod trials;

fn fixture(p: &str) -> String {
    let path = format!("{}/../../tests/fixtures/{p}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The track with the defaults (one set for every recording), no calibration. PyShoe's format declares its
/// gyro samples interval means, the defaults' fallback, so this is also the track its declaration gives.
fn default_track(rec: &imu_core::Recording) -> imu_core::navigation::position::Track {
    assert_eq!(Format::PyShoe.gyro_stamp(), Some(GyroStamp::IntervalMean));
    let o = TrackOptions::default();
    assert_eq!(o.declared_by(Format::PyShoe.gyro_stamp()).eskf(), o.eskf());
    track(rec, None, &o, &mut Silent).unwrap()
}

/// A gzip-compressed PyShoe trial of tests/fixtures/pyshoe-vicon (`trials::read_trial`).
fn pyshoe_gz(name: &str) -> pyshoe::PyShoeTrial {
    trials::read_trial(name).unwrap()
}

/// Two walking trials from two sessions with the defaults (one set for every recording, chosen by
/// leave-one-session-out cross-validation in `benches/position_cv.rs`), scored as PyShoe scores: within
/// 1.2 x PyShoe's per-trial optimised best (`trials.json`: 0.029 m on both, thresholds tuned on each
/// trial's own truth), and stances within 10 % of PyShoe's labelled ones (label runs joined across
/// gaps shorter than a swing, as the track counts its own: 15 and 14 stances for 17 runs each).
#[test]
fn pyshoe_walks_within_pyshoes_best() {
    for (name, best_m) in [
        ("2017-11-22-11-48-35", 0.029),
        ("2017-12-15-18-00-13", 0.029),
    ] {
        let trial = pyshoe_gz(name);
        let t = default_track(&trial.recording);
        let s = score(&t.position_m, &trial.vicon_m);
        let labelled = stance_periods(&trial.zv, &trial.recording.t_s, MIN_SWING_S).len();
        assert_eq!(stance_onsets(&trial.zv), 17, "{name}: label runs");
        let choice = t.summary.threshold.as_ref().unwrap();
        println!(
            "{name}: ARMSE {:.4} m PyShoe-aligned ({:.4} m least squares), PyShoe best {best_m} m; {} stances, {labelled} labelled; {}",
            s.armse_m, s.armse_least_squares_m, t.summary.stance_periods, choice.reason
        );
        assert!(t.summary.smoothed);
        assert!(s.armse_m <= 1.2 * best_m, "{name}: ARMSE {} m", s.armse_m);
        let off = (t.summary.stance_periods as f64 - labelled as f64).abs() / labelled as f64;
        assert!(
            off <= 0.1,
            "{name}: {} stances, {labelled} labelled",
            t.summary.stance_periods
        );
    }
}

/// A saturated gyro (`gyro_saturation`): on PyShoe's 2017-11-27-11-13-10 the x axis sits at about -9.6
/// rad/s in 16 strides. With the defaults (the saturation rule on: the attitude's uncertainty widened
/// about the saturated axis, so the next stance corrects the heading the clipped rotation took with it)
/// the track scores well under its score with the rule off (0.060 m against 0.118 m, PyShoe's best
/// 0.094 m), and its heading drift against Vicon shrinks; on an unclipped trial the rule finds no ceiling
/// and changes nothing.
#[test]
fn a_saturated_gyro_widens_the_attitude_and_heading_holds() {
    let trial = pyshoe_gz("2017-11-27-11-13-10");
    let on = default_track(&trial.recording);
    let off = track(
        &trial.recording,
        None,
        &TrackOptions {
            gyr_saturation: None,
            ..TrackOptions::default()
        },
        &mut Silent,
    )
    .unwrap();
    let (s_on, s_off) = (
        score(&on.position_m, &trial.vicon_m),
        score(&off.position_m, &trial.vicon_m),
    );
    println!(
        "2017-11-27-11-13-10: ARMSE {:.4} m with the saturation rule, {:.4} m without (least squares {:.4} / {:.4} m)",
        s_on.armse_m, s_off.armse_m, s_on.armse_least_squares_m, s_off.armse_least_squares_m
    );
    assert!(s_off.armse_m > 0.1, "{}", s_off.armse_m);
    assert!(s_on.armse_m < 0.6 * s_off.armse_m, "{}", s_on.armse_m);
    assert!(
        s_on.armse_m < 0.094,
        "under PyShoe's per-trial best: {}",
        s_on.armse_m
    );
    let d = TrackOptions::default().gyr_saturation.unwrap();
    let gyr = trial.recording.gyr().unwrap();
    let c = d
        .for_gyro(gyr, Format::PyShoe.gyro_full_scale_rad_s())
        .expect("x clips")
        .ceiling;
    assert!(
        c.level_rad_s[0][0] > 9.0 && c.level_rad_s[0][0] < 9.6,
        "{c:?}"
    );
    // The summary says what it found: the x axis's negative side, with its samples.
    let rep = on.summary.gyr_saturation.as_ref().expect("reported");
    assert_eq!(rep.sides.len(), 1, "{rep:?}");
    let side = rep.sides[0];
    assert!(
        side.axis == 0 && side.negative && side.samples >= 16,
        "{side:?}"
    );
    assert!(
        on.summary.to_string().contains("x <= -9."),
        "{}",
        on.summary
    );
    assert_eq!(off.summary.gyr_saturation, None);
    let quiet = pyshoe_gz("2017-11-22-11-27-30");
    assert_eq!(d.for_gyro(quiet.recording.gyr().unwrap(), None), None);
    assert_eq!(default_track(&quiet.recording).summary.gyr_saturation, None);
}

/// The same walk with a 30 s wait before and after (the foot's own still samples played back and forth,
/// `trials::with_wait`; 80 s of standing for 24 s of walking): the threshold and the footfalls are the
/// walk's, and the walk's part of the track still scores within 1.5 x PyShoe's best (0.029 m). Counting
/// every window for the stance floor instead (`motion_decades` 0) drops the threshold to the noise of the
/// standing foot and loses the walk's stances.
#[test]
fn a_wait_before_and_after_a_walk_changes_nothing() {
    let trial = pyshoe_gz("2017-12-15-18-00-13");
    let o = TrackOptions::default();
    let plain = track(&trial.recording, None, &o, &mut Silent).unwrap();
    let (rec, walk) = trials::with_wait(&trial, 30.0);
    let waited = track(&rec, None, &o, &mut Silent).unwrap();
    let gamma =
        |t: &imu_core::navigation::position::Track| t.summary.threshold.as_ref().unwrap().gamma;
    assert!(
        (gamma(&waited) / gamma(&plain) - 1.0).abs() < 0.01,
        "threshold {} after the wait, {} without",
        gamma(&waited),
        gamma(&plain)
    );
    assert_eq!(waited.footfalls.len(), plain.footfalls.len());
    let s = score(&waited.position_m[walk], &trial.vicon_m);
    assert!(
        s.armse_m <= 1.5 * 0.029,
        "ARMSE {} m after the wait",
        s.armse_m
    );
    let every = TrackOptions {
        adaptive: imu_core::navigation::adaptive_threshold::AdaptiveThresholdOptions {
            motion_decades: 0.0,
            ..o.adaptive
        },
        ..o
    };
    let naive = track(&rec, None, &every, &mut Silent).unwrap();
    assert!(
        gamma(&naive) < 0.2 * gamma(&plain) && naive.footfalls.len() < plain.footfalls.len() / 2,
        "every window: threshold {}, {} footfalls",
        gamma(&naive),
        naive.footfalls.len()
    );
}

/// Independent of the mounting and of the sample rate: the same walk with its body frame turned by an
/// arbitrary rotation (the sensor strapped on sideways and tilted), and the walk at 100 Hz (each two
/// samples averaged, as a sensor's own low-pass filter would before a slower output; picking every second
/// sample instead aliases the heel strike and scores 1.3 x worse), scores within 15 % of the walk as
/// recorded (PyShoe's alignment takes out the heading the turn gives the track) and finds the same
/// footfalls; so does the walk with one sample in seven lost (within 20 %) (the rest keep their times: steps of 10 ms
/// among the recorded 4.1-5.8 ms ones, as a dropped USB frame leaves them; `t_s` is used throughout).
#[test]
fn a_walk_scores_alike_mounted_any_way_and_at_half_the_rate() {
    use nalgebra::Vector3;
    let trial = pyshoe_gz("2017-12-15-18-00-13");
    let r = &trial.recording;
    let o = TrackOptions::default();
    let plain = track(r, None, &o, &mut Silent).unwrap();
    let base = score(&plain.position_m, &trial.vicon_m).armse_m;
    let alike = |what: &str, rec: &imu_core::Recording, vicon: &[Vector3<f64>], within: f64| {
        let t = track(rec, None, &o, &mut Silent).unwrap();
        let s = score(&t.position_m, vicon).armse_m;
        println!(
            "{what}: ARMSE {s:.4} m (as recorded {base:.4} m), {} footfalls ({})",
            t.footfalls.len(),
            plain.footfalls.len()
        );
        assert!(
            (s - base).abs() <= within * base,
            "{what}: ARMSE {s} m, {base} m as recorded"
        );
        assert_eq!(
            t.footfalls.len(),
            plain.footfalls.len(),
            "{what}: footfalls"
        );
    };
    // The walk with new times and its acc and gyr columns rebuilt by `each`.
    type Rebuild<'a> = dyn Fn(&[Vector3<f64>]) -> Vec<Vector3<f64>> + 'a;
    let with = |t_s: Vec<f64>, each: &Rebuild| imu_core::Recording {
        t_s,
        acc: r.acc.as_deref().map(each),
        gyr: r.gyr.as_deref().map(each),
        mag: None,
        temp_c: None,
    };

    let turn = nalgebra::Rotation3::from_euler_angles(0.7, -2.1, 1.2);
    let turned = with(r.t_s.clone(), &|v| v.iter().map(|x| turn * x).collect());
    alike("turned", &turned, &trial.vicon_m, 0.15);

    let pairs = r.len() / 2;
    let mean_of_pairs = |v: &[Vector3<f64>]| {
        (0..pairs)
            .map(|i| (v[2 * i] + v[2 * i + 1]) / 2.0)
            .collect()
    };
    let t_half = (0..pairs).map(|i| (r.t_s[2 * i] + r.t_s[2 * i + 1]) / 2.0);
    alike(
        "100 Hz",
        &with(t_half.collect(), &mean_of_pairs),
        &mean_of_pairs(&trial.vicon_m),
        0.15,
    );

    let kept: Vec<usize> = (0..r.len()).filter(|k| k % 7 != 3).collect();
    let pick = |v: &[Vector3<f64>]| kept.iter().map(|&k| v[k]).collect::<Vec<_>>();
    let t_kept = kept.iter().map(|&k| r.t_s[k]).collect();
    // Within 20 %: the rolling foot's pivot lever (`EskfNoise::pivot_lever_m`) takes the walk as recorded
    // from 0.0307 to 0.0277 m and the one with lost samples only from 0.0335 to 0.0326 m.
    alike(
        "one sample in seven lost",
        &with(t_kept, &pick),
        &pick(&trial.vicon_m),
        0.2,
    );
}

/// On a flat floor the level-floor constraint keeps every trial flat, however fast the foot swings:
/// on 2017-12-15-18-01-18 (strides of 1.3-1.5 m, the foot at up to 4 m/s) the height the filter
/// predicts at a stance's first sample is 4-9 cm below the floor before that sample's zero-velocity
/// update and 0-2 cm after it; judged before the update, 8 of its 25 stances started new levels and the
/// track ended 0.25 m below its start (Vicon: 2 mm).
#[test]
fn a_fast_walk_on_a_flat_floor_stays_flat() {
    for name in [
        "2017-12-15-18-01-18",
        "2017-11-27-11-12-18",
        "2018-02-22-10-08-52",
    ] {
        let trial = pyshoe_gz(name);
        let t = default_track(&trial.recording);
        let truth = trial.vicon_m.last().unwrap().z - trial.vicon_m[0].z;
        let end = t.position_m.last().unwrap().z - t.position_m[0].z;
        println!("{name}: end height {end:.3} m (Vicon {truth:.3} m)");
        assert!(
            end.abs() < 0.05,
            "{name}: ends {end} m from the start's height"
        );
    }
}

#[test]
fn pyshoe_vicon_armse_at_most_pyshoes_best() {
    let trial = pyshoe::read(&fixture("pyshoe-vicon/2017-11-22-11-48-35.csv")).unwrap();
    // The defaults (no tuning on this trial: PyShoe's 0.029 m is with a threshold optimised per trial).
    let zupt = default_track(&trial.recording);
    let s = score(&zupt.position_m, &trial.vicon_m);
    let (a2, ap) = (s.armse_least_squares_m, s.armse_m);
    // Agreement of our SHOE detector with PyShoe's optimal SHOE labels.
    let agree = zupt
        .stance
        .iter()
        .zip(&trial.zv)
        .filter(|(a, b)| a == b)
        .count() as f64
        / trial.zv.len() as f64;
    let thesis = track(
        &trial.recording,
        None,
        &TrackOptions {
            method: TrackMethod::Thesis,
            ..TrackOptions::default()
        },
        &mut Silent,
    );
    let thesis_err = thesis
        .as_ref()
        .map(|t| score(&t.position_m, &trial.vicon_m).armse_m)
        .unwrap_or(f64::NAN);
    println!(
        "PyShoe trial, default settings: ZUPT ARMSE 2-D {ap:.4} m with PyShoe's alignment, {a2:.4} m least squares; \
         detector agrees with zv_shoe_opt on {:.1}% of samples; thesis pipeline ARMSE 2-D {thesis_err:.1} m",
        100.0 * agree
    );
    assert!(ap <= 0.031, "ARMSE {ap} m, PyShoe's best 0.029 m");
    assert!(agree > 0.9, "detector agreement {agree}");
    // The thesis pipeline has no correction: metres off within the 20 s trial.
    assert!(thesis_err > 1.0, "thesis pipeline error {thesis_err} m");
    // With PyShoe's own optimal labels the filter does about as well as with our detector.
    let opts = TrackOptions::default();
    let out = imu_core::navigation::zupt_eskf::run(
        &trial.recording.t_s,
        trial.recording.acc().unwrap(),
        trial.recording.gyr().unwrap(),
        None,
        &trial.zv,
        &imu_core::navigation::zupt_eskf::EskfOptions {
            noise: opts.noise,
            init_gyr_bias_rad_s: opts.gyr_bias_floor_rad_s,
            level_floor: opts.level_floor,
            ..Default::default()
        },
        &mut |_| true,
    )
    .unwrap();
    let l2 = score(&out.position_m, &trial.vicon_m).armse_m;
    println!("PyShoe trial with zv_shoe_opt labels, forward filter only: ARMSE 2-D {l2:.4} m");
    assert!(
        (l2 - ap).abs() < 0.04,
        "{l2} with zv labels, {ap} with our detector"
    );
}

fn ngimu(name: &str) -> imu_core::Recording {
    trials::xio_walk(name).unwrap()
}

fn cal_inertial(name: &str) -> imu_core::Recording {
    xio::read_cal_inertial_and_mag(&fixture(&format!("xio-gait/{name}")))
        .unwrap()
        .recording
}

/// The track defaults with the gyro sample convention x-io's format declares (`Format::gyro_stamp`: point
/// samples), as a caller that knows the file's format runs them.
fn xio_options(format: Format) -> TrackOptions {
    TrackOptions::default()
        .declared_by(format.gyro_stamp())
        .with_full_scale(format.gyro_full_scale_rad_s())
}

/// x-io's published end-point errors (3-D, `gait_tracking.py` prints the norm of the last position):
/// 82 mm (short walk), 421 mm (long walk). With the gyro read as x-io's format declares (point samples) the
/// loops close better than read as interval means (the filter's fallback): 29 / 50 mm against 48 / 136 mm.
/// Their format declares the NGIMU's +-2000 deg/s, which the walks never near, so the saturation rule finds
/// no ceiling (undeclared, its recurrence test would take the long walk's -383 deg/s gait peaks, 4 strides
/// within 5 %, for one).
#[test]
fn xio_ngimu_loops_close() {
    assert_eq!(Format::XioNgimu.gyro_stamp(), Some(GyroStamp::Instant));
    for (name, xio_m) in [("short_walk.csv", 0.082), ("long_walk.csv", 0.421)] {
        let rec = ngimu(name);
        let o = xio_options(Format::XioNgimu);
        let t = track(&rec, None, &o, &mut Silent).unwrap();
        let end = t.position_m.last().unwrap() - t.position_m[0];
        // The stamp compared alone, the saturation rule off (undeclared, as interval means read without a
        // full scale, it would find the long walk's gait peaks a ceiling).
        let no_sat = |o: TrackOptions| TrackOptions {
            gyr_saturation: None,
            ..o
        };
        let point = track(&rec, None, &no_sat(o), &mut Silent).unwrap();
        let means = track(&rec, None, &no_sat(TrackOptions::default()), &mut Silent).unwrap();
        let (point_end, means_end) = (point.summary.end_to_start_m, means.summary.end_to_start_m);
        println!(
            "{name}: gyro as point samples (declared) end point {point_end:.3} m, as interval means {means_end:.3} m \
             (saturation rule off); with the defaults {:.3} m",
            end.norm()
        );
        assert!(point_end < 0.7 * means_end, "{name}: {point_end} m");
        assert_eq!(
            t.summary.gyr_saturation, None,
            "{name}: no ceiling under 2000 deg/s"
        );
        assert!(
            (end.norm() - point_end).abs() < 1e-12,
            "{name}: the defaults are the stamp's"
        );
        // Without the level-floor resets: zero-velocity updates alone leave a false climb.
        let free = track(
            &rec,
            None,
            &TrackOptions {
                level_floor: None,
                ..o
            },
            &mut Silent,
        )
        .unwrap();
        let free_end = free.position_m.last().unwrap() - free.position_m[0];
        let thesis = track(
            &rec,
            None,
            &TrackOptions {
                method: TrackMethod::Thesis,
                ..TrackOptions::default()
            },
            &mut Silent,
        )
        .unwrap();
        println!(
            "{name}: ZUPT end point {:.3} m from the start (horizontal {:.3} m, vertical {:.3} m) after {:.1} m, \
             {} level-floor resets; without them {:.3} m (vertical {:.3} m); thesis pipeline {:.0} m; x-io {xio_m} m",
            end.norm(),
            end.xy().norm(),
            end.z,
            t.summary.distance_m,
            t.summary.height_resets,
            free_end.norm(),
            free_end.z,
            thesis.summary.end_to_start_m
        );
        assert!(end.norm() <= xio_m, "{name}: end point {} m", end.norm());
        assert!(end.z.abs() < 0.01, "{name}: vertical {} m", end.z);
        assert!(t.summary.height_resets > 1000);
        assert!(t.summary.distance_m > 20.0);
        // The horizontal part is the same filter with or without the floor (the resets touch z only).
        assert!((end.xy() - free_end.xy()).norm() < 1e-9);
        assert!(
            free_end.z > 0.2,
            "{name}: free vertical drift {} m",
            free_end.z
        );
        assert!(thesis.summary.end_to_start_m > 100.0);
    }
}

#[test]
fn xio_stairs_climb_and_straight_line() {
    let o = xio_options(Format::XioCalInertialAndMag);
    let t = track(
        &cal_inertial("stairsAndCorridor_CalInertialAndMag.csv"),
        None,
        &o,
        &mut Silent,
    )
    .unwrap();
    let c = climb(&t.position_m);
    println!(
        "stairs and corridor: climb {c:.2} m, {:.1} m walked",
        t.summary.distance_m
    );
    assert!((c - 3.0).abs() < 0.3, "climb {c} m");

    let t = track(
        &cal_inertial("spiralStairs_CalInertialAndMag.csv"),
        None,
        &o,
        &mut Silent,
    )
    .unwrap();
    let c = climb(&t.position_m);
    println!("spiral stairs: climb {c:.2} m");
    assert!((5.0..6.5).contains(&c), "climb {c} m");

    let rec = cal_inertial("straightLine_CalInertialAndMag.csv");
    let t = track(&rec, None, &o, &mut Silent).unwrap();
    let s = straightness(&t.position_m).unwrap();
    let len = end_to_start(&t.position_m);
    println!(
        "straight line: {len:.2} m long, max lateral deviation {:.3} m ({:.1}% of the length)",
        s * len,
        100.0 * s
    );
    assert!(s < 0.05, "straightness {s}");
    assert!(len > 15.0, "length {len}");
    assert!(
        t.summary.heading_note().is_some(),
        "no magnetometer: heading is unobservable"
    );
    // With the magnetometer (x-io's files are calibrated): one judgement per still run, and the corridor's
    // field is disturbed (its norm runs 13-69 uT against 32 uT at the start), so the gate refuses nearly
    // every stance and the track is no worse than without it.
    let m = track(
        &rec,
        None,
        &TrackOptions {
            magnetometer: Some(true),
            ..o
        },
        &mut Silent,
    )
    .unwrap();
    let sm = straightness(&m.position_m).unwrap();
    let h = m.summary.heading;
    println!(
        "straight line with the magnetometer: {h}, straightness {:.1}%",
        100.0 * sm
    );
    assert_eq!(h.taken + h.refused(), m.summary.stances);
    assert!(h.norm_off > h.refused() / 2, "{h}");
    assert_eq!(m.summary.heading_updates, h.taken);
    assert!(sm <= s + 1e-3, "with the magnetometer {sm}, without {s}");
    assert!(sm < 0.05, "straightness with magnetometer {sm}");
}

/// The track with options `o`, and with heuristic drift elimination added to them.
fn without_and_with(
    rec: &imu_core::Recording,
    o: TrackOptions,
) -> (
    imu_core::navigation::position::Track,
    imu_core::navigation::position::Track,
) {
    let hde = TrackOptions {
        drift_elimination: Some(Default::default()),
        ..o
    };
    (
        track(rec, None, &o, &mut Silent).unwrap(),
        track(rec, None, &hde, &mut Silent).unwrap(),
    )
}

/// Heuristic drift elimination (`drift_elimination`, off by default): on x-io's walks along a building's
/// corridor the straight strides hold heading to its axis and the smoothing pass puts the strides already
/// walked on it (the straight line's largest lateral deviation falls from 2.2 % to under 1 % of its
/// length); the long loop, whose two long legs run 2 degrees off antiparallel, closes far worse (0.37
/// against 0.05 m, still inside x-io's own 0.42 m): the option is for corridors only; on a PyShoe trial that
/// walks in circles round a Vicon room no three strides run straight, so it leaves that track alone.
#[test]
fn drift_elimination_holds_corridor_walks_and_leaves_circles_alone() {
    let rec = cal_inertial("straightLine_CalInertialAndMag.csv");
    let (off, on) = without_and_with(&rec, xio_options(Format::XioCalInertialAndMag));
    let (s_off, s_on) = (
        straightness(&off.position_m).unwrap(),
        straightness(&on.position_m).unwrap(),
    );
    let c = on.summary.drift_elimination.unwrap();
    println!(
        "straight line: max lateral deviation {:.1}% of the length without, {:.1}% with ({c})",
        100.0 * s_off,
        100.0 * s_on
    );
    assert!(off.summary.drift_elimination.is_none());
    assert!(c.taken >= 6, "{c}");
    assert!(s_on < 0.5 * s_off, "{s_on} against {s_off}");
    assert!(c.straightened >= 8, "{c}");
    assert!(on
        .summary
        .to_string()
        .contains("building-axis heading updates"));
    assert!(on
        .summary
        .heading_note()
        .unwrap()
        .contains("drift elimination"));

    let rec = ngimu("long_walk.csv");
    let o = xio_options(Format::XioNgimu);
    let (off, on) = without_and_with(&rec, o);
    println!(
        "long walk: end point {:.3} m without, {:.3} m with ({})",
        off.summary.end_to_start_m,
        on.summary.end_to_start_m,
        on.summary.drift_elimination.unwrap()
    );
    assert!(
        on.summary.end_to_start_m < 0.421,
        "long walk end point {}",
        on.summary.end_to_start_m
    );

    let trial = pyshoe_gz("2017-11-22-11-22-03");
    let o = TrackOptions::default().declared_by(Format::PyShoe.gyro_stamp());
    let (off, on) = without_and_with(&trial.recording, o);
    let (a, b) = (
        score(&off.position_m, &trial.vicon_m).armse_m,
        score(&on.position_m, &trial.vicon_m).armse_m,
    );
    let c = on.summary.drift_elimination.unwrap();
    println!("PyShoe 2017-11-22-11-22-03 (walks in circles): ARMSE {a:.4} m without, {b:.4} m with ({c})");
    assert!(c.taken <= 2, "{c}");
    assert!(c.turning > 10, "{c}");
    assert!((b - a).abs() < 0.05 * a, "{b} against {a}");
}
