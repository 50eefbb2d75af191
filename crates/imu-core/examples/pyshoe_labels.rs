//! Our zero-velocity filter fed PyShoe's own zero-velocity labels (`zv_shoe_opt`, the SHOE detector at the
//! threshold PyShoe tuned on each trial), scored as PyShoe scores (`pyshoe_score`), beside PyShoe's own
//! error with those labels (`trials.json`'s `shoe_error_m`). It isolates the filter from stance detection:
//! a ratio above 1 here is the filter's doing, not the detector's.
//!
//! `cargo run --release -p imu-core --example pyshoe_labels` (optional env: `ZV` zero-velocity sigma m/s,
//! `ACC` accelerometer noise density, `BIAS=0` no bias states, `GREST=0` fixed g, `SMOOTH=1`, `DT=1` a
//! constant step; `MANUAL=1` runs the loop by hand with `W0`, `INITG`, `ATT`, `YAW`, `G` knobs).

#[path = "../benches/common/pyshoe_trials.rs"]
#[allow(dead_code)]
mod trials;

use imu_core::navigation::pyshoe_score::score;
use imu_core::navigation::zupt_eskf::{self, EskfNoise, EskfOptions};

#[derive(serde::Deserialize)]
struct ShoeInfo {
    trial: String,
    shoe_error_m: f64,
}

fn env_f(name: &str) -> Option<f64> {
    std::env::var(name).ok().and_then(|s| s.parse().ok())
}

fn main() -> Result<(), String> {
    if env_f("XIO") == Some(1.0) {
        return xio_loops();
    }
    let all = trials::load_all()?;
    let path = format!("{}/trials.json", trials::fixture_dir());
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
    let shoe: Vec<ShoeInfo> = serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
    let d = EskfOptions::default();
    // The track defaults' filter noise (`TrackOptions`), unless overridden.
    let tn = imu_core::navigation::position::TrackOptions::default().noise;
    let mut o = EskfOptions {
        noise: EskfNoise {
            zero_velocity_mps: env_f("ZV").unwrap_or(tn.zero_velocity_mps),
            acc_mps2_per_sqrt_hz: env_f("ACC").unwrap_or(tn.acc_mps2_per_sqrt_hz),
            ..d.noise
        },
        smooth: env_f("SMOOTH").is_some_and(|v| v != 0.0),
        g_from_rest: env_f("GREST").is_none_or(|v| v != 0.0),
        gyro_bias_from_rest: env_f("BIASG0").is_some_and(|v| v != 0.0),
        align_samples: env_f("ALIGN").map_or(d.align_samples, |v| v as usize),
        ..d
    };
    if env_f("BIAS") == Some(0.0) {
        o.init_acc_bias_mps2 = 0.0;
        o.init_gyr_bias_rad_s = 0.0;
        o.noise.acc_bias_walk = 0.0;
        o.noise.gyr_bias_walk = 0.0;
    }
    println!("| trial | ours m | PyShoe SHOE m | ratio |");
    println!("|---|---:|---:|---:|");
    let mut ratios = Vec::new();
    for t in &all {
        let rec = &t.data.recording;
        let acc = rec.acc().map_err(|e| e.to_string())?;
        let gyr = rec.gyr().map_err(|e| e.to_string())?;
        let n = rec.t_s.len();
        let t_s: Vec<f64> = if env_f("DT") == Some(1.0) {
            let step = (rec.t_s[n - 1] - rec.t_s[0]) / (n - 1) as f64;
            (0..n).map(|k| rec.t_s[0] + k as f64 * step).collect()
        } else {
            rec.t_s.clone()
        };
        let pos = if env_f("MANUAL") == Some(1.0) {
            manual(&t_s, acc, gyr, &t.data.zv, &o)
        } else {
            zupt_eskf::run(&t_s, acc, gyr, None, &t.data.zv, &o, &mut |_| true)
                .ok_or("cancelled")?
                .position_m
        };
        let s = score(&pos, &t.data.vicon_m);
        let py = shoe
            .iter()
            .find(|s| s.trial == t.info.trial)
            .map_or(f64::NAN, |s| s.shoe_error_m);
        let r = s.armse_m / py;
        ratios.push(r);
        println!(
            "| {} | {:.4} | {:.3} | {:.2} |",
            t.info.trial, s.armse_m, py, r
        );
    }
    ratios.sort_by(f64::total_cmp);
    let n = ratios.len();
    println!(
        "median ratio {:.2}, worst {:.2}",
        0.5 * (ratios[(n - 1) / 2] + ratios[n / 2]),
        ratios[n - 1]
    );
    Ok(())
}

/// The filter loop by hand with PyShoe-like start: alignment over `W0` samples (20), initial gyro bias
/// from it only when `INITG=1`, initial attitude sigma `ATT` deg on all axes (yaw too when `YAW=1`).
fn manual(
    t_s: &[f64],
    acc: &[nalgebra::Vector3<f64>],
    gyr: &[nalgebra::Vector3<f64>],
    zv: &[bool],
    o: &EskfOptions,
) -> Vec<nalgebra::Vector3<f64>> {
    use imu_core::navigation::strapdown;
    use nalgebra::Vector3;
    let n = t_s.len();
    let w0 = env_f("W0").map_or(20, |v| v as usize).clamp(1, n);
    let mean_a = acc[..w0].iter().sum::<Vector3<f64>>() / w0 as f64;
    let mean_g = gyr[..w0].iter().sum::<Vector3<f64>>() / w0 as f64;
    let bg = if env_f("INITG") == Some(1.0) {
        mean_g
    } else {
        Vector3::zeros()
    };
    let q0 = strapdown::initial_attitude(&mean_a, 0.0);
    let mut opts = *o;
    if let Some(g) = env_f("G") {
        opts.g_mps2 = g;
    }
    let mut f = zupt_eskf::ZuptEskf::new(q0, bg, opts);
    let att = env_f("ATT").unwrap_or(0.1).to_radians();
    for i in 6..9 {
        f.p[(i, i)] = att * att;
    }
    if env_f("YAW") != Some(1.0) {
        f.p[(8, 8)] = 1e-12;
    }
    let mut out = vec![f.nav.p_m];
    for k in 1..n {
        f.predict(&acc[k], &gyr[k], t_s[k] - t_s[k - 1]);
        if zv[k] {
            f.update_still(&gyr[k]);
        }
        out.push(f.nav.p_m);
    }
    out
}

/// `XIO=1`: x-io's closed loops with the track defaults, `ALIGN`, `BIASG0`, `ZV` overriding them.
fn xio_loops() -> Result<(), String> {
    use imu_core::navigation::position::{track, TrackOptions};
    let d = TrackOptions::default();
    let o = TrackOptions {
        align_samples: env_f("ALIGN").map_or(d.align_samples, |v| v as usize),
        gyro_bias_from_rest: env_f("BIASG0").map_or(d.gyro_bias_from_rest, |v| v != 0.0),
        noise: EskfNoise {
            zero_velocity_mps: env_f("ZV").unwrap_or(d.noise.zero_velocity_mps),
            acc_mps2_per_sqrt_hz: env_f("ACC").unwrap_or(d.noise.acc_mps2_per_sqrt_hz),
            ..d.noise
        },
        ..d
    };
    for (name, xio_m) in trials::XIO_LOOPS {
        let rec = trials::xio_walk(name)?;
        let t = track(&rec, None, &o, &mut imu_core::Silent).map_err(|e| e.to_string())?;
        let end = t.position_m[t.position_m.len() - 1] - t.position_m[0];
        println!(
            "x-io {name}: end point {:.3} m (x-io {xio_m} m)",
            end.norm()
        );
    }
    Ok(())
}
