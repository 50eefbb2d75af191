//! What PyShoe's score would be if one part of the track were right (issue 19): per PyShoe Vicon trial,
//! the track with the defaults scored as PyShoe scores (start on the start, turned by the direction of the
//! sample 0.8 m out), then with that alignment but the track first scaled by the trial's own best scale,
//! then turned by the best rotation about the start (a heading right on average), then the best rotation
//! and scale about the start. Each as a ratio to PyShoe's per-trial best. It tells whether heading or
//! stride length stands between the track and the 0.95 goal: neither alone reaches it.
//!
//! `cargo run --release -p imu-core --example score_ceiling`

#[path = "../benches/common/pyshoe_trials.rs"]
#[allow(dead_code)]
mod trials;

use imu_core::navigation::position::{track, TrackOptions};
use imu_core::navigation::pyshoe_score::{align_plots, to_pyshoe_frame};
use imu_core::navigation::track_metrics::armse;
use imu_core::Silent;
use nalgebra::{Complex, Vector3};

/// The track (start on the truth's start) turned and scaled by the complex factor `a` about the start.
fn turned(
    est: &[Vector3<f64>],
    e0: Vector3<f64>,
    t0: Vector3<f64>,
    a: Complex<f64>,
) -> Vec<Vector3<f64>> {
    est.iter()
        .map(|p| {
            let z = Complex::new(p.x - e0.x, p.y - e0.y) * a;
            Vector3::new(t0.x + z.re, t0.y + z.im, p.z)
        })
        .collect()
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    0.5 * (v[(n - 1) / 2] + v[n / 2])
}

fn main() -> Result<(), String> {
    let all = trials::load_all()?;
    let o = TrackOptions::default();
    println!("| trial | PyShoe-aligned | + best scale | best rotation about the start | best rotation and scale | best scale |");
    println!("|---|---:|---:|---:|---:|---:|");
    let mut cols: [Vec<f64>; 4] = Default::default();
    for t in &all {
        let tr = track(&t.data.recording, None, &o, &mut Silent).map_err(|e| e.to_string())?;
        let est = to_pyshoe_frame(&tr.position_m);
        let truth = &t.data.vicon_m;
        let n = est.len().min(truth.len());
        let (est, truth) = (&est[..n], &truth[..n]);
        let (e0, t0) = (est[0], truth[0]);
        let z = |p: &Vector3<f64>, o: &Vector3<f64>| Complex::new(p.x - o.x, p.y - o.y);
        // Least squares about the start: a = sum conj(e) v / sum |e|^2 (rotation and scale).
        let (num, den) =
            est.iter()
                .zip(truth)
                .fold((Complex::new(0.0, 0.0), 0.0), |(s, d), (e, v)| {
                    let (ze, zv) = (z(e, &e0), z(v, &t0));
                    (s + ze.conj() * zv, d + ze.norm_sqr())
                });
        let best = num / den;
        let (scale, rot) = (best.norm(), best / best.norm());
        let (py, _) = align_plots(est, truth);
        let py_rot = Complex::from_polar(1.0, py.yaw_rad);
        let b = t.info.best_error_m;
        let r = [
            armse(&py.apply_all(est), truth, 2) / b,
            armse(&turned(est, e0, t0, py_rot * scale), truth, 2) / b,
            armse(&turned(est, e0, t0, rot), truth, 2) / b,
            armse(&turned(est, e0, t0, best), truth, 2) / b,
        ];
        for (c, v) in cols.iter_mut().zip(r) {
            c.push(v);
        }
        println!(
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {scale:.4} |",
            t.info.trial, r[0], r[1], r[2], r[3]
        );
    }
    let names = [
        "PyShoe-aligned",
        "+ best scale",
        "best rotation about the start",
        "best rotation and scale",
    ];
    for (name, c) in names.iter().zip(cols.iter_mut()) {
        let worst = c.iter().cloned().fold(0.0, f64::max);
        println!("{name}: median ratio {:.3}, worst {worst:.2}", median(c));
    }
    Ok(())
}
