//! Issue 18, "done when" first bullet, natively: the simulated board (thesis distortions of 6.3.1-6.3.3,
//! datasheet noise, 200 Hz) is calibrated as the page does it, the whole board in one flow (`calibrate_all` on
//! the page's 12-pose recording, gyro samples stamped as Eq. 6.1 interval means), and the calibration is then
//! applied to a stop-and-go straight line (thesis 6.6.4) and to a walk with turns. Each is tracked as the
//! Position screen tracks a board moved by hand (`TrackOptions::hand_held`, ZUPT) and compared with the track
//! of the same motion measured by ideal sensors (same seed, so the same noise): after one rotation about the
//! vertical through the start (the body frame's heading is a gauge), the largest deviation must stay within
//! 1 % of the distance travelled. The raw distorted track must not (the check can fail), and the set's frame
//! check must pass.

use imu_core::calibration::calibrate_all::{calibrate_all, AllOptions};
use imu_core::calibration::frame_consistency::check_frames;
use imu_core::calibration::sensor_delay::DelayOptions;
use imu_core::calibration::{CalibrationSet, Method};
use imu_core::navigation::position::{track, TrackOptions};
use imu_core::simulation::stop_and_go::StopAndGo;
use imu_core::simulation::{simulate, Distortions, Noise, Scenario, SimConfig, Trajectory};
use imu_core::{Recording, Silent};
use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use std::f64::consts::FRAC_PI_2;
use std::sync::Arc;

/// The bound of the issue: largest deviation from the ideal sensors' track over the distance travelled.
const BOUND: f64 = 0.01;

/// The page's simulated board (src/source/simulated.rs): 200 Hz, datasheet noise, seed 1, 60 s loops.
fn board(scenario: Scenario, distortions: Distortions) -> Recording {
    simulate(&SimConfig {
        scenario,
        seed: 1,
        rate_hz: 200.0,
        duration_s: 60.0,
        noise: Noise::Datasheet,
        distortions,
        ..SimConfig::default()
    })
    .unwrap()
    .recording
}

/// The page's "Calibrate the whole board (one frame)" (the worker's `CalibrateAll` job): improved methods,
/// the order chosen from the recording, the lag estimate told that gyro samples are interval means.
fn calibrate_board() -> CalibrationSet {
    let scenario = Scenario::StaticPoses { n: 12 };
    let stamp = scenario.gyro_stamp();
    let rec = board(scenario, Distortions::thesis());
    let mut opts = AllOptions::with_method(Method::Improved);
    opts.gyro.delay = Some(DelayOptions {
        gyro_stamp: stamp,
        ..DelayOptions::default()
    });
    let r = calibrate_all(&rec, None, &opts, &mut Silent).unwrap();
    eprintln!("order: {:?} ({})", r.order, r.order_reason);
    for s in &r.steps {
        match &s.outcome {
            Ok(c) => eprintln!("{:?}: {:?}", s.kind, c.model),
            Err(e) => eprintln!("{:?}: {e}", s.kind),
        }
    }
    r.set
}

/// A walk with turns at the stops: a 1 m x 0.6 m rectangle, each side a minimum-jerk move, each corner a
/// 90 degree turn in place about the vertical, with still holds between (the ZUPTs of a hand-moved board).
/// It starts along `start_rad` (counter-clockwise from the world's x, east).
struct RectangleWalk {
    start_rad: f64,
}

const HOLD_S: f64 = 1.0;
const MOVE_S: f64 = 2.0;
const TURN_S: f64 = 1.5;
const SIDES: [f64; 4] = [1.0, 0.6, 1.0, 0.6];

fn min_jerk(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
}

impl RectangleWalk {
    /// Starting east.
    const EAST: RectangleWalk = RectangleWalk { start_rad: 0.0 };

    /// Heading (rad) and position (m) at `t_s`: 2 s hold, then per side move, hold, turn, hold.
    fn state(&self, t_s: f64) -> (f64, Vector3<f64>) {
        let mut t = t_s - 2.0;
        let mut heading: f64 = self.start_rad;
        let mut p = Vector3::zeros();
        for &len in &SIDES {
            let dir = Vector3::new(heading.cos(), heading.sin(), 0.0);
            if t < MOVE_S {
                return (heading, p + dir * len * min_jerk(t / MOVE_S));
            }
            t -= MOVE_S;
            p += dir * len;
            if t < HOLD_S {
                return (heading, p);
            }
            t -= HOLD_S;
            if t < TURN_S {
                return (heading + FRAC_PI_2 * min_jerk(t / TURN_S), p);
            }
            t -= TURN_S;
            heading += FRAC_PI_2;
            if t < HOLD_S {
                return (heading, p);
            }
            t -= HOLD_S;
        }
        (heading, p)
    }

    fn distance_m(&self) -> f64 {
        SIDES.iter().sum()
    }
}

impl Trajectory for RectangleWalk {
    fn duration_s(&self) -> f64 {
        2.0 + SIDES.len() as f64 * (MOVE_S + TURN_S + 2.0 * HOLD_S)
    }
    fn orientation(&self, t_s: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.state(t_s).0)
    }
    fn position_m(&self, t_s: f64) -> Vector3<f64> {
        self.state(t_s).1
    }
}

/// The Position screen's track of `rec` for a board moved by hand (`position_jobs::track_job`, hand-held,
/// ZUPT, threshold chosen from the recording).
fn track_of(rec: &Recording, cal: Option<&CalibrationSet>) -> Vec<Vector3<f64>> {
    track(rec, cal, &TrackOptions::hand_held(), &mut Silent)
        .unwrap()
        .position_m
}

/// Largest deviation of `est` from `ideal` after the best rotation about the vertical through the start
/// (both tracks start at the origin), m, and that rotation, deg.
fn deviation_after_yaw(est: &[Vector3<f64>], ideal: &[Vector3<f64>]) -> (f64, f64) {
    assert_eq!(est.len(), ideal.len());
    let (e0, i0) = (est[0], ideal[0]);
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for (e, i) in est.iter().zip(ideal) {
        let (e, i) = (e - e0, i - i0);
        sxx += e.x * i.x + e.y * i.y;
        sxy += e.x * i.y - e.y * i.x;
    }
    let yaw = sxy.atan2(sxx);
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw);
    let max = est
        .iter()
        .zip(ideal)
        .map(|(e, i)| (r * (e - e0) - (i - i0)).norm())
        .fold(0.0, f64::max);
    (max, yaw.to_degrees())
}

/// Path length of a track, m.
fn path_length(p: &[Vector3<f64>]) -> f64 {
    p.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

struct Compared {
    /// Largest deviation over the path length after the best yaw, calibrated and raw.
    calibrated: f64,
    raw: f64,
    /// The same without the yaw: the body frame's heading gauge left in.
    calibrated_unrotated: f64,
    /// The best yaw for the calibrated track, deg.
    yaw_deg: f64,
}

/// Tracks `scenario` measured by ideal sensors, by the distorted board calibrated with `set`, and raw.
fn compare(
    name: &str,
    scenario: Scenario,
    truth_distance_m: f64,
    set: &CalibrationSet,
) -> Compared {
    let ideal = track_of(&board(scenario.clone(), Distortions::none()), None);
    let distorted = board(scenario, Distortions::thesis());
    let calibrated = track_of(&distorted, Some(set));
    let raw = track_of(&distorted, None);
    let length = path_length(&ideal);
    let (dev_cal, yaw_cal) = deviation_after_yaw(&calibrated, &ideal);
    let (dev_raw, yaw_raw) = deviation_after_yaw(&raw, &ideal);
    eprintln!(
        "{name}: ideal path {length:.3} m (truth {truth_distance_m:.3} m); calibrated: max {dev_cal:.4} m = {:.2} % after {yaw_cal:.2} deg; raw: max {dev_raw:.4} m = {:.2} % after {yaw_raw:.2} deg",
        100.0 * dev_cal / length,
        100.0 * dev_raw / length
    );
    let unrotated = calibrated
        .iter()
        .zip(&ideal)
        .map(|(e, i)| ((e - calibrated[0]) - (i - ideal[0])).norm())
        .fold(0.0, f64::max);
    eprintln!(
        "  without the yaw: max {unrotated:.4} m = {:.2} %",
        100.0 * unrotated / length
    );
    Compared {
        calibrated: dev_cal / length,
        raw: dev_raw / length,
        calibrated_unrotated: unrotated / length,
        yaw_deg: yaw_cal,
    }
}

#[test]
fn whole_board_calibration_tracks_like_ideal_sensors() {
    let set = calibrate_board();
    let check = set
        .frame_check
        .as_ref()
        .expect("calibrate_all runs the frame check on a recording of still poses");
    eprintln!("{}", check.summary());
    assert!(check.passed(), "{}", check.summary());

    let line = StopAndGo::new(1.0, 4);
    let straight = compare(
        "stop-and-go line",
        Scenario::StopAndGo {
            distance_m: line.distance_m,
            legs: line.legs,
        },
        line.total_distance_m(),
        &set,
    );
    let walk = RectangleWalk::EAST;
    let turns = compare(
        "walk with turns",
        Scenario::Custom(Arc::new(RectangleWalk::EAST)),
        walk.distance_m(),
        &set,
    );
    for (name, c) in [("stop-and-go line", &straight), ("walk with turns", &turns)] {
        assert!(
            c.calibrated <= BOUND,
            "{name}: calibrated track deviates {:.2} % of the path from the ideal sensors' (bound {:.0} %)",
            100.0 * c.calibrated,
            100.0 * BOUND
        );
        assert!(
            c.calibrated_unrotated > BOUND,
            "{name}: without the yaw the calibrated track is within {:.2} %, yet the accelerometer-first gauge turns the body frame by {:.2} deg",
            100.0 * c.calibrated_unrotated,
            c.yaw_deg
        );
        assert!(
            c.raw > BOUND,
            "{name}: the raw distorted track is within {:.2} %: the check cannot fail",
            100.0 * c.raw
        );
    }
    // One rotation of the body frame: both motions need the same yaw (within the tracks' noise).
    assert!(
        (straight.yaw_deg - turns.yaw_deg).abs() < 0.5,
        "the line needs {:.2} deg and the walk {:.2} deg: not one rotation of the body frame",
        straight.yaw_deg,
        turns.yaw_deg
    );

    // Negative control: the gyrometer turned 3 deg about x against the accelerometer's frame (sensors in
    // different frames, as separate per-sensor steps can leave them) must fail the frame check.
    let mut bad = set.clone();
    let gyro = bad.gyrometer.as_mut().unwrap();
    let turn = Rotation3::from_axis_angle(&Vector3::x_axis(), 3f64.to_radians());
    gyro.model.t *= turn.matrix();
    let scenario = Scenario::StaticPoses { n: 12 };
    let rec = board(scenario, Distortions::thesis());
    let bad_check = check_frames(&rec, &bad, &AllOptions::default().accel.static_options).unwrap();
    eprintln!("gyro turned 3 deg: {}", bad_check.summary());
    assert!(!bad_check.passed(), "{}", bad_check.summary());
    let bad_line = compare(
        "stop-and-go line, gyro turned 3 deg",
        Scenario::StopAndGo {
            distance_m: 1.0,
            legs: 4,
        },
        4.0,
        &bad,
    );
    let bad_walk = compare(
        "walk with turns, gyro turned 3 deg",
        Scenario::Custom(Arc::new(RectangleWalk::EAST)),
        RectangleWalk::EAST.distance_m(),
        &bad,
    );
    eprintln!(
        "gyro turned 3 deg: line {:.2} %, walk {:.2} %",
        100.0 * bad_line.calibrated,
        100.0 * bad_walk.calibrated
    );
    // The turns see the misframed gyro (the tilt it leaves after each 90 deg turn) where the straight line
    // barely does; the 1 % track bound is looser than the frame check's 1 deg.
    assert!(
        bad_walk.calibrated > 2.0 * turns.calibrated,
        "the misframed gyro moves the walk only from {:.2} % to {:.2} %",
        100.0 * turns.calibrated,
        100.0 * bad_walk.calibrated
    );
}

/// Largest distance between two tracks that both start at the origin, m (no rotation fitted).
fn deviation(est: &[Vector3<f64>], truth: &[Vector3<f64>]) -> f64 {
    est.iter()
        .zip(truth)
        .map(|(e, t)| ((e - est[0]) - (t - truth[0])).norm())
        .fold(0.0, f64::max)
}

/// Issue 19 item 2, "the track can be drawn north-up": the walk with turns starting 50 deg from east
/// (the track's own frame then starts 50 deg off the world's), tracked with the magnetometer. Turned
/// north-up (`MagneticNorth`, from the start's field) it matches the simulation's world (x east, y north)
/// within 1 % of the path with no rotation fitted, for ideal sensors and for the distorted board
/// calibrated as the page does it (whose accelerometer-first body frame is turned by a gauge yaw that
/// north-up removes too). A steel desk at the start (a 10 uT offset while the board stands there) leaves
/// north unconfirmed: no later stance agrees with the start's field.
#[test]
fn north_up_tracks_lie_in_the_world_frame_without_a_fitted_turn() {
    let walk = || {
        Scenario::Custom(Arc::new(RectangleWalk {
            start_rad: 50f64.to_radians(),
        }))
    };
    let sim = |distortions| {
        simulate(&SimConfig {
            scenario: walk(),
            seed: 1,
            rate_hz: 200.0,
            noise: Noise::Datasheet,
            distortions,
            ..SimConfig::default()
        })
        .unwrap()
    };
    let opts = TrackOptions {
        magnetometer: Some(true),
        ..TrackOptions::hand_held()
    };
    let ideal = sim(Distortions::none());
    let length = path_length(&ideal.truth.position_m);
    let check = |name: &str, rec: &Recording, cal: Option<&CalibrationSet>| {
        let t = track(rec, cal, &opts, &mut Silent).unwrap();
        let north = t.summary.north.expect("the magnetometer was used");
        eprintln!("{name}: {}; {}", t.summary.heading, north.sentence());
        assert!(north.is_confirmed(), "{name}: {}", north.sentence());
        let up = north.rotate(&t.position_m);
        let (turned, as_is) = (
            deviation(&up, &ideal.truth.position_m) / length,
            deviation(&t.position_m, &ideal.truth.position_m) / length,
        );
        eprintln!(
            "{name}: north-up {:.2} % of the {length:.2} m path, in the track's own frame {:.2} %",
            100.0 * turned,
            100.0 * as_is
        );
        assert!(turned <= BOUND, "{name}: north-up {:.2} %", 100.0 * turned);
        assert!(
            as_is > 10.0 * BOUND,
            "{name}: the check cannot fail ({:.2} %)",
            100.0 * as_is
        );
        t
    };
    check("ideal sensors", &ideal.recording, None);
    let set = calibrate_board();
    assert!(set.magnetometer.is_some());
    check(
        "calibrated board",
        &sim(Distortions::thesis()).recording,
        Some(&set),
    );

    let mut desk = ideal.recording.clone();
    let t_s = desk.t_s.clone();
    for (m, t) in desk.mag.as_mut().unwrap().iter_mut().zip(&t_s) {
        if *t < 2.0 {
            *m += Vector3::new(10.0, 0.0, 0.0);
        }
    }
    let t = track(&desk, None, &opts, &mut Silent).unwrap();
    let north = t.summary.north.unwrap();
    eprintln!(
        "steel desk at the start: {}; {}",
        t.summary.heading,
        north.sentence()
    );
    assert_eq!(north.confirmed_by, 0, "{}", north.sentence());
    assert!(!north.is_confirmed() && t.summary.to_string().contains("cannot be drawn north-up"));
}
