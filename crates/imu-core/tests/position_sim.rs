//! Position on simulated recordings: the thesis pipeline noise-free (6.4) with exact and small-angle
//! rotation and each quadrature, its drift with noise against theory (1/2 b t^2; t^(3/2) for white
//! acceleration noise, exponent fitted over Monte-Carlo runs), and the zero-velocity filter on the
//! thesis's hand-moved stop-and-go experiment (6.6.4) with the MPU-9250's datasheet noise.

use imu_core::math::quadrature::Rule;
use imu_core::navigation::position::{track, TrackMethod, TrackOptions};
use imu_core::navigation::thesis_pipeline::{thesis_track, RotationForm, ThesisOptions};
use imu_core::simulation::{simulate, Noise, Scenario, SimConfig};
use imu_core::Silent;
use nalgebra::Vector3;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

const G: f64 = 9.80665;

fn stop_and_go(noise: Noise, legs: usize, seed: u64) -> imu_core::simulation::Simulated {
    simulate(&SimConfig {
        scenario: Scenario::StopAndGo {
            distance_m: 1.0,
            legs,
        },
        noise,
        seed,
        ..Default::default()
    })
    .unwrap()
}

/// Largest position error over the first `t_max` seconds, m.
fn max_error(t: &[f64], est: &[Vector3<f64>], truth: &[Vector3<f64>], t_max: f64) -> f64 {
    t.iter()
        .zip(est.iter().zip(truth))
        .filter(|(t, _)| **t <= t_max)
        .map(|(_, (e, g))| (e - g).norm())
        .fold(0.0, f64::max)
}

#[test]
fn thesis_pipeline_noise_free_matches_truth() {
    let sim = stop_and_go(Noise::None, 3, 1);
    let r = &sim.recording;
    let rest = 0..((imu_core::simulation::stop_and_go::INITIAL_HOLD_S * 200.0) as usize);
    let mut exact_err = f64::NAN;
    let mut small_err = f64::NAN;
    for rotation in [RotationForm::Exact, RotationForm::SmallAngle] {
        for rule in Rule::ALL {
            let opts = ThesisOptions {
                rule,
                rotation,
                mean_rate: true,
                ..Default::default()
            };
            let tr = thesis_track(
                &r.t_s,
                r.acc().unwrap(),
                r.gyr().unwrap(),
                rest.clone(),
                &opts,
            )
            .unwrap();
            let e = max_error(&r.t_s, &tr.position_m, &sim.truth.position_m, 10.0);
            println!("noise-free stop-and-go, {rotation:?} rotation, {rule:?}: max error over 10 s {:.4} mm", 1e3 * e);
            if rotation == RotationForm::Exact && rule == Rule::Trapezoid {
                exact_err = e;
            }
            if rotation == RotationForm::SmallAngle && rule == Rule::Trapezoid {
                small_err = e;
            }
            // Exact rotation: below 1 mm with every rule but the first-order rectangle.
            if rotation == RotationForm::Exact && rule != Rule::Rectangle {
                assert!(e < 1e-3, "{rotation:?} {rule:?}: {e} m");
            }
        }
    }
    assert!(exact_err < 1e-3, "{exact_err}");
    // The small-angle form of Eq. 3.21 (re-orthonormalised by Gram-Schmidt) leaks gravity: millimetres.
    println!(
        "small-angle (Eq. 3.21) error {:.2} mm vs exact {:.4} mm",
        1e3 * small_err,
        1e3 * exact_err
    );
    assert!(
        small_err > 10.0 * exact_err && small_err < 0.02,
        "{small_err}"
    );
}

/// A still, level board: `n` samples at 200 Hz, the first `rest` noise-free (so the gravity estimate is
/// exact), then `bias` added and white noise of `sigma` per axis on the accelerometer only.
fn still_board(
    n: usize,
    rest: usize,
    bias: Vector3<f64>,
    sigma: f64,
    rng: &mut StdRng,
) -> (Vec<f64>, Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
    let normal = Normal::new(0.0, sigma.max(1e-300)).unwrap();
    let t: Vec<f64> = (0..n).map(|k| k as f64 / 200.0).collect();
    let acc = (0..n)
        .map(|k| {
            let mut a = Vector3::new(0.0, 0.0, G);
            if k >= rest {
                a += bias;
                if sigma > 0.0 {
                    a += Vector3::new(normal.sample(rng), normal.sample(rng), normal.sample(rng));
                }
            }
            a
        })
        .collect();
    (t, acc, vec![Vector3::zeros(); n])
}

#[test]
fn residual_bias_grows_as_half_b_t_squared() {
    let mut rng = StdRng::seed_from_u64(7);
    let b = Vector3::new(1e-3 * G, 0.0, 0.0); // 1 mg
    let (t, acc, gyr) = still_board(200 + 2000, 200, b, 0.0, &mut rng);
    let tr = thesis_track(&t, &acc, &gyr, 0..200, &ThesisOptions::default()).unwrap();
    let tm = t[t.len() - 1] - 0.5 * (t[199] + t[200]);
    let want = 0.5 * b.x * tm * tm;
    let got = tr.position_m.last().unwrap().x;
    println!("1 mg residual bias: {got:.4} m after {tm:.2} s, theory 1/2 b t^2 = {want:.4} m");
    assert!((got - want).abs() < 0.01 * want, "{got} vs {want}");
}

#[test]
fn white_acceleration_noise_grows_as_t_to_the_three_halves() {
    // MPU-9250 datasheet density 300 ug/sqrt(Hz) at 200 Hz.
    let density = 300e-6 * G;
    let sigma = density * 200f64.sqrt();
    let runs = 300;
    let times = [1.0, 2.0, 4.0, 8.0];
    let mut sq = [0.0; 4];
    let mut rng = StdRng::seed_from_u64(11);
    for _ in 0..runs {
        let (t, acc, gyr) = still_board(200 + 1601, 200, Vector3::zeros(), sigma, &mut rng);
        let tr = thesis_track(&t, &acc, &gyr, 0..200, &ThesisOptions::default()).unwrap();
        for (i, &tt) in times.iter().enumerate() {
            let k = 200 + (tt * 200.0) as usize;
            sq[i] += tr.position_m[k].x.powi(2);
        }
    }
    let rms: Vec<f64> = sq.iter().map(|s| (s / runs as f64).sqrt()).collect();
    // Least-squares slope of log(rms) against log(t).
    let xs: Vec<f64> = times.iter().map(|t: &f64| t.ln()).collect();
    let ys: Vec<f64> = rms.iter().map(|r| r.ln()).collect();
    let (mx, my) = (xs.iter().sum::<f64>() / 4.0, ys.iter().sum::<f64>() / 4.0);
    let slope = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
    let theory8 = imu_core::navigation::drift_budget::white_acc_error_m(density, 8.0);
    println!(
        "white noise, {runs} runs: rms position {:?} m at {times:?} s; fitted exponent {slope:.3} (theory 1.5); at 8 s {:.4} m vs N t^1.5/sqrt 3 = {theory8:.4} m",
        rms.iter().map(|r| (r * 1e4).round() / 1e4).collect::<Vec<_>>(),
        rms[3]
    );
    assert!((slope - 1.5).abs() < 0.1, "exponent {slope}");
    assert!(
        (rms[3] / theory8 - 1.0).abs() < 0.15,
        "{} vs {theory8}",
        rms[3]
    );
}

#[test]
fn stop_and_go_with_datasheet_noise_ends_within_two_percent() {
    let legs = 4;
    let sim = stop_and_go(Noise::Datasheet, legs, 3);
    let moved = legs as f64 * 1.0;
    let zupt = track(
        &sim.recording,
        None,
        &TrackOptions::hand_held(),
        &mut Silent,
    )
    .unwrap();
    let end_truth = *sim.truth.position_m.last().unwrap();
    let err = (zupt.position_m.last().unwrap() - end_truth).norm();
    let still_ok = zupt
        .stance
        .iter()
        .zip(&sim.truth.static_mask)
        .filter(|(a, b)| a == b)
        .count() as f64
        / zupt.stance.len() as f64;
    let thesis = track(
        &sim.recording,
        None,
        &TrackOptions {
            method: TrackMethod::Thesis,
            ..TrackOptions::hand_held()
        },
        &mut Silent,
    )
    .unwrap();
    let thesis_err = (thesis.position_m.last().unwrap() - end_truth).norm();
    println!(
        "stop-and-go {legs} x 1 m, datasheet noise: ZUPT end error {:.1} mm ({:.2}% of {moved} m), stance agrees with truth on {:.1}%; thesis pipeline {:.3} m; distance travelled {:.3} m; {}",
        1e3 * err,
        100.0 * err / moved,
        100.0 * still_ok,
        thesis_err,
        zupt.summary.distance_m,
        zupt.summary
    );
    assert!(err <= 0.02 * moved, "end error {err} m");
    assert!(thesis_err > err, "the thesis pipeline should drift more");
    assert!(still_ok > 0.9);
}
