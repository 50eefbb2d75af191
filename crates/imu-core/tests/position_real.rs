//! Position on real recordings (tests/fixtures): PyShoe's Vicon trial (ARMSE against the foot's Vicon
//! track), x-io's NGIMU loops (end-point distance from the start), x-io's stairs (climb) and straight
//! line (straightness); the thesis pipeline's error on the same data, beside the filter's.

use imu_core::io::import::{pyshoe, xio};
use imu_core::navigation::position::{track, TrackMethod, TrackOptions};
use imu_core::navigation::track_metrics::{
    align_least_squares, align_pyshoe, armse, climb, end_to_start, straightness,
};
use imu_core::Silent;
use nalgebra::Vector3;

fn fixture(p: &str) -> String {
    let path = format!("{}/../../tests/fixtures/{p}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// PyShoe's pipeline outputs its z-down navigation frame with z negated (`x[:, 2] = -x[:, 2]` in
/// INS.py): a reflection, and its Vicon ground truth is expressed in that reflected frame. Our track
/// (right-handed, z up) maps to it by y -> -y; no rotation can do that, so it is applied before aligning.
fn to_pyshoe_frame(p: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    p.iter().map(|v| Vector3::new(v.x, -v.y, v.z)).collect()
}

/// (ARMSE 2-D least-squares alignment, ARMSE 3-D, ARMSE 2-D with PyShoe's one-point alignment), m.
fn pyshoe_errors(track_m: &[Vector3<f64>], vicon: &[Vector3<f64>]) -> (f64, f64, f64) {
    let est = to_pyshoe_frame(track_m);
    let a = align_least_squares(&est, vicon).apply_all(&est);
    let p = align_pyshoe(&est, vicon, 0.8).apply_all(&est);
    (
        armse(&a, vicon, 2),
        armse(&a, vicon, 3),
        armse(&p, vicon, 2),
    )
}

#[test]
fn pyshoe_vicon_armse_at_most_pyshoes_best() {
    let trial = pyshoe::read(&fixture("pyshoe-vicon/2017-11-22-11-48-35.csv")).unwrap();
    // The defaults (no tuning on this trial: PyShoe's 0.029 m is with a threshold optimised per trial).
    let zupt = track(
        &trial.recording,
        None,
        &TrackOptions::default(),
        &mut Silent,
    )
    .unwrap();
    let (a2, a3, ap) = pyshoe_errors(&zupt.position_m, &trial.vicon_m);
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
        .map(|t| pyshoe_errors(&t.position_m, &trial.vicon_m).0)
        .unwrap_or(f64::NAN);
    println!(
        "PyShoe trial, default settings: ZUPT ARMSE 2-D {a2:.4} m, 3-D {a3:.4} m, 2-D with PyShoe's alignment {ap:.4} m; \
         detector agrees with zv_shoe_opt on {:.1}% of samples; thesis pipeline ARMSE 2-D {thesis_err:.1} m",
        100.0 * agree
    );
    assert!(a2 <= 0.029, "ARMSE {a2} m above PyShoe's 0.029 m");
    assert!(a3 <= 0.035, "3-D ARMSE {a3} m");
    assert!(agree > 0.93, "detector agreement {agree}");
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
    let (l2, _, _) = pyshoe_errors(&out.position_m, &trial.vicon_m);
    println!("PyShoe trial with zv_shoe_opt labels: ARMSE 2-D {l2:.4} m");
    assert!(
        (l2 - a2).abs() < 0.005,
        "{l2} with zv labels, {a2} with our detector"
    );
}

fn ngimu(name: &str) -> imu_core::Recording {
    xio::read_ngimu(&fixture(&format!("xio-gait/{name}")))
        .unwrap()
        .recording
}

fn cal_inertial(name: &str) -> imu_core::Recording {
    xio::read_cal_inertial_and_mag(&fixture(&format!("xio-gait/{name}")))
        .unwrap()
        .recording
}

/// x-io's published end-point errors (3-D, `gait_tracking.py` prints the norm of the last position):
/// 82 mm (short walk), 421 mm (long walk).
#[test]
fn xio_ngimu_loops_close() {
    for (name, xio_m) in [("short_walk.csv", 0.082), ("long_walk.csv", 0.421)] {
        let rec = ngimu(name);
        let t = track(&rec, None, &TrackOptions::default(), &mut Silent).unwrap();
        let end = t.position_m.last().unwrap() - t.position_m[0];
        // Without the level-floor resets: zero-velocity updates alone leave a false climb.
        let free = track(
            &rec,
            None,
            &TrackOptions {
                level_floor: None,
                ..TrackOptions::default()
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
    let t = track(
        &cal_inertial("stairsAndCorridor_CalInertialAndMag.csv"),
        None,
        &TrackOptions::default(),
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
        &TrackOptions::default(),
        &mut Silent,
    )
    .unwrap();
    let c = climb(&t.position_m);
    println!("spiral stairs: climb {c:.2} m");
    assert!((5.0..6.5).contains(&c), "climb {c} m");

    let rec = cal_inertial("straightLine_CalInertialAndMag.csv");
    let t = track(&rec, None, &TrackOptions::default(), &mut Silent).unwrap();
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
    // With the magnetometer (x-io's are calibrated): heading updates are applied where the field is clean.
    let m = track(
        &rec,
        None,
        &TrackOptions {
            magnetometer: Some(true),
            ..TrackOptions::default()
        },
        &mut Silent,
    )
    .unwrap();
    let sm = straightness(&m.position_m).unwrap();
    println!(
        "straight line with magnetometer heading: {} updates, straightness {:.1}%",
        m.summary.heading_updates,
        100.0 * sm
    );
    assert!(m.summary.heading_updates > 100);
    assert_eq!(
        m.summary.heading_note(),
        None,
        "heading came from the magnetometer"
    );
    assert!(sm < 0.05, "straightness with magnetometer {sm}");
}
