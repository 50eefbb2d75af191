//! How the track's heading wanders on the 16 PyShoe Vicon trials (issue 19): per trial, the heading error
//! at PyShoe's alignment point (its one-point yaw minus the least-squares yaw), the stride-by-stride heading
//! error after PyShoe's alignment (`benches/common/heading.rs`), its slope against time and distance, and
//! the score. And the x-io walks: end point, lateral deviation of the straight line.
//!
//! `cargo run --release -p imu-core --example heading_drift` with the track defaults; env knobs to try a
//! change without editing code: `ZARU=sigma_rad_s` (zero-angular-rate updates in stance), `YAW=sigma_rad_s` heading hold in stance (tried with the hold only where the gyro is quiet, |w| under 0.02-0.04 rad/s per sample or a 50-100 ms window's peak under 0.05-0.1 rad/s, at 0.003-0.03 rad/s: the x-io straight line's lateral RMS 0.067-0.080 m and PyShoe 1.06-1.09 / 2.01-2.07, but x-io's loops 65-78 / 117-173 mm against 29 / 50: on x-io the rate at rest is not the heading drift in motion, so no such gate was kept), `BGW=` gyro bias
//! random walk, `BG0=` initial gyro-bias sigma (rad/s), `DT=1` a constant step (the mean) instead of `t_s`, `BREST=1` the initial gyro bias from the first still run (worse: median |drift| 6.88 -> 17.9 deg/min, ratio 1.51 / 5.54, because the standing walkers' still runs read 0.001-0.012 rad/s where the hand-held trials' truly still ones read under 0.0006; `ZARU=0.01` gives 2.27 / 4.94; keeping the default bias covariance with that mean gives 1.39 / 5.16 and x-io's loops 94 / 123 mm; the vertical axis's mean alone 1.55 / 5.50; only the hand-held trials' and x-io's first still runs scatter at the gyro's noise, 0.006-0.02 rad/s a sample, the standing walkers' 0.015-0.14), `MAG=1` (x-io: magnetometer heading updates),
//! `ZLY=1` zero-velocity updates leave yaw alone (`zupt_leaves_yaw`; `ZLY=2` the vertical
//! gyro bias too), `SMOOTH=0` forward filter only, `HDE=1` heuristic drift elimination (`drift_elimination`), `ACCDELAY=d` the accelerometer read d samples after the gyro (PyShoe trials; stride length against Vicon's is printed), `CONING=1` the two-sample coning term (`coning`), `GSCALE=x,y,z` / `ASCALE=x,y,z` the gyro's / accelerometer's samples scaled per axis (issue 19: 1.02 on the gyro's y lengthens the strides to 0.985 of Vicon's, median 1.05, worst 2.21; on its x or z it ruins heading, 1.7-1.9; 1.02 on every accelerometer axis gives 0.993 and 1.00 / 2.37 but would read 10.0 m/s^2 at rest, and the rest reading is g to 0.2 %; 1.02 on the accelerometer's x alone, the axis the rest reading leaves untested, gives 0.983 and 1.01 / 2.31, but the hand-carried 2018-02-09-11-19-39 goes 0.84 -> 1.89: `examples/stride_length`; `CLIPFIX=1` repairs the gyro where it clips (`unclip`: PyShoe's y axis flattens at about -9.1 rad/s on 7 of the 16 trials, 9-96 samples each): 2017-11-22-11-22-03 1.14 -> 1.08, 2017-11-27-11-13-10 1.25 -> 1.12, 2017-12-15-17-59-19 1.04 -> 1.00, 2017-11-27-11-11-24 0.77 -> 0.76, the rest unchanged, median 1.07 and worst 2.13 unchanged; not in the track because its level rule (7.5 rad/s) is read off this sensor, and a level-free rule (flat above 4 rad/s for 15 ms) also takes 220-400 real samples per unclipped trial; `CLIPFIX=2` a level-free ceiling rule instead (`ceiling_runs`: per axis and sign, the samples within `CEIL_BAND` (0.03) of the recording's extreme, where that side has at least `CEIL_RUNS` (8) such runs: a saturated axis piles stride after stride at one level), repaired the same way: it touches 4 of the 16 trials and no unclipped one, 2017-11-22-11-22-03 1.14 -> 1.10, 2017-11-27-11-12-18 1.08 -> 1.03, 2017-12-15-17-59-19 1.04 -> 0.97, 2017-12-15-18-01-18 0.99 -> 1.01, median 1.06, worst 2.13 (band 0.02-0.05, 4-8 runs: 1.06-1.07 / 2.13); the x axis of 2017-11-27 hits about -9.6 rad/s in 1-4 sample runs, and a parabola through their shoulders reads less than the plateau, so a short clip cannot be repaired from its neighbours; not kept: the median barely moves),
//! `SAT=sigma_rad_s` the saturated-gyro rule's spread (`gyro_saturation`, on by default: `SAT=0` turns it
//! off; `SAT_BAND`, `SAT_RUNS` its ceiling test; in sample, off against on: median |drift| 6.88 against
//! 5.50 deg/min, forward only 6.54 against 3.76; 2017-11-27-11-13-10 1.25 -> 0.64),
//! `PIVOT=m` a rolling foot's pivot lever (`EskfNoise::pivot_lever_m`, 0.05 m by default; in sample 0: median
//! 1.05, worst 2.13, strides 0.973 of Vicon's; 0.05: 1.00 / 2.12, 0.976; 0.1: 0.98 / 2.09; 0.2: 0.96 / 2.03, 0.981,
//! but x-io's long loop then ends 0.169 m off, 0.050 m at 0; the variance along w x r's own axes, zero along w,
//! instead: 0.98-0.96 / 2.08-2.13 and the long loop 0.19-0.38 m),
//! `ACCDELAY=d` again (issue 19, in sample): 0.5 and 1 sample lengthen the strides to 0.979 / 0.987 and take
//! the median to 0.95 / 0.97, but the slow and hand-carried trials go 2017-11-22-11-27-30 1.13 -> 1.53 / 1.86,
//! 2018-02-09-11-19-39 0.84 -> 1.15 / 2.16 and the worst to 3.65 / 5.27; the gyro advanced by a sample instead
//! scores alike (0.95 in sample; least squares on 2018-02-09-11-19-39 0.027 -> 0.047 m): a lag that helps fast
//! strides and hurts slow ones is no lag.
//! `TSV=file` writes every stride's error (trial, t_s, walked_m, error_deg) for a plot, `SVG=file` draws
//! heading error against time and against the distance walked for every trial.

#[path = "../benches/common/gyro_clipping.rs"]
mod gyro_clipping;
#[path = "../benches/common/heading.rs"]
mod heading;
#[path = "../benches/common/pyshoe_trials.rs"]
#[allow(dead_code)]
mod trials;

use imu_core::navigation::drift_elimination::HdeOptions;
use imu_core::navigation::position::{track, GyrSaturationOptions, TrackOptions};
use imu_core::navigation::pyshoe_score::score;
use imu_core::Silent;

fn env_f(name: &str) -> Option<f64> {
    std::env::var(name).ok().and_then(|s| s.parse().ok())
}

/// CLIPFIX=1: each run where a gyro axis clips (`gyro_clipping::clipped_runs`, through its last flat sample's
/// successor) replaced by the least-squares parabola in the sample index through the three samples on
/// either side, where that parabola reads more than the plateau.
fn unclip(g: &mut [nalgebra::Vector3<f64>]) {
    let runs: Vec<(usize, usize, usize)> = gyro_clipping::clipped_runs(g)
        .into_iter()
        .map(|(ax, i, j)| (ax, i, j + 1))
        .collect();
    repair(g, &runs);
}

/// CLIPFIX=2: a ceiling the axis hits again and again (`gyro_clipping::ceiling_runs`), repaired the same way.
fn unclip_ceiling(g: &mut [nalgebra::Vector3<f64>]) {
    let band = env_f("CEIL_BAND").unwrap_or(0.03);
    let min_runs = env_f("CEIL_RUNS").unwrap_or(8.0) as usize;
    let runs = gyro_clipping::ceiling_runs(g, band, min_runs);
    repair(g, &runs);
}

/// Each run (axis, first, last inclusive) replaced by the parabola through three samples on either side.
fn repair(g: &mut [nalgebra::Vector3<f64>], runs: &[(usize, usize, usize)]) {
    let n = g.len();
    for &(ax, i, end) in runs {
        if i < 3 || end + 3 >= n {
            continue;
        }
        let mid = (i + end) as f64 / 2.0;
        let pts: Vec<(f64, f64)> = (i - 3..i)
            .chain(end + 1..end + 4)
            .map(|k| (k as f64 - mid, g[k][ax]))
            .collect();
        let m = nalgebra::Matrix3::<f64>::from_fn(|r, c| {
            pts.iter().map(|p| p.0.powi((r + c) as i32)).sum()
        });
        let b = nalgebra::Vector3::<f64>::from_fn(|r, _| {
            pts.iter().map(|p| p.0.powi(r as i32) * p.1).sum()
        });
        let Some(c) = m.lu().solve(&b) else { continue };
        for (k, v) in g.iter_mut().enumerate().take(end + 1).skip(i) {
            let x = k as f64 - mid;
            let f = c[0] + c[1] * x + c[2] * x * x;
            if f.abs() > v[ax].abs() && f.signum() == v[ax].signum() {
                v[ax] = f;
            }
        }
    }
}

fn options() -> TrackOptions {
    let mut o = TrackOptions::default();
    if let Some(s) = env_f("ZARU") {
        o.zero_rate = s > 0.0;
        o.noise.zero_rate_rad_s = s;
    }
    if let Some(s) = env_f("YAW") {
        o.yaw_rate_hold_rad_s = (s > 0.0).then_some(s);
    }
    if let Some(s) = env_f("BGW") {
        o.noise.gyr_bias_walk = s;
    }
    if let Some(s) = env_f("BG0") {
        o.gyr_bias_floor_rad_s = s;
    }
    if let Some(b) = env_f("BREST") {
        o.gyro_bias_from_rest = b > 0.0;
    }
    if let Some(m) = env_f("MAG") {
        o.magnetometer = Some(m > 0.0);
    }
    if let Some(b) = env_f("ZLY") {
        o.zupt_leaves_yaw = b > 0.0;
        o.zupt_leaves_yaw_bias = b > 1.0;
    }
    if let Some(b) = env_f("CONING") {
        o.coning = b > 0.0;
    }
    if let Some(b) = env_f("HDE") {
        // HDE=1: the defaults; HDE=x (x != 1): heading update sigma x deg.
        o.drift_elimination = (b > 0.0).then(|| HdeOptions {
            sigma_rad: if b == 1.0 {
                HdeOptions::default().sigma_rad
            } else {
                b.to_radians()
            },
            ..Default::default()
        });
    }
    if let Some(s) = env_f("SAT") {
        // SAT=sigma_rad_s (0: off), SAT_BAND=fraction, SAT_RUNS=count (`GyrSaturationOptions`; the
        // track's defaults where not given).
        let d = TrackOptions::default().gyr_saturation;
        o.gyr_saturation = (s > 0.0).then(|| GyrSaturationOptions {
            band: env_f("SAT_BAND").unwrap_or(d.map_or(0.05, |d| d.band)),
            min_runs: env_f("SAT_RUNS").map_or(d.map_or(4, |d| d.min_runs), |r| r as usize),
            sigma_rad_s: s,
        });
    }
    if let Some(b) = env_f("SMOOTH") {
        o.smooth = b > 0.0;
    }
    if let Some(r) = env_f("PIVOT") {
        o.noise.pivot_lever_m = r;
    }
    o
}

/// The heading the zero-velocity updates applied on `rec` with the track's own stances, deg: the sum of
/// their yaw corrections (`EskfTrack::zupt_yaw_rad`).
fn zupt_yaw_deg(rec: &imu_core::Recording, stance: &[bool], o: &TrackOptions) -> f64 {
    let (Ok(acc), Ok(gyr)) = (rec.acc(), rec.gyr()) else {
        return f64::NAN;
    };
    imu_core::navigation::zupt_eskf::run(&rec.t_s, acc, gyr, None, stance, &o.eskf(), &mut |_| true)
        .map_or(f64::NAN, |e| e.zupt_yaw_rad.to_degrees())
}

/// Where PyShoe's alignment falls back to its sample 300 (the estimate never 0.8 m from its start), the
/// turn it applies is the direction of whatever the two tracks moved by then: the ARMSE over every turn of
/// the track about its start (1 deg steps), as a range and as the mean over turns, beside the one PyShoe's
/// rule picked.
fn fallback_spread(
    info: &trials::TrialInfo,
    track_m: &[nalgebra::Vector3<f64>],
    vicon_m: &[nalgebra::Vector3<f64>],
    s: &imu_core::navigation::pyshoe_score::PyShoeScore,
) -> Option<String> {
    use imu_core::navigation::pyshoe_score::{to_pyshoe_frame, ALIGN_DIST_M, FALLBACK_INDEX};
    let est = to_pyshoe_frame(track_m);
    let n = est.len().min(vicon_m.len());
    if !s.fell_back || n <= FALLBACK_INDEX {
        return None;
    }
    let moved = |p: &[nalgebra::Vector3<f64>]| (p[FALLBACK_INDEX] - p[0]).xy().norm();
    let (e0, t0) = (est[0], vicon_m[0]);
    let per_turn: Vec<f64> = (0..360)
        .map(|deg| {
            let r = nalgebra::Rotation3::from_axis_angle(
                &nalgebra::Vector3::z_axis(),
                f64::from(deg).to_radians(),
            );
            let turned: Vec<_> = est[..n].iter().map(|p| r * (p - e0) + t0).collect();
            imu_core::navigation::track_metrics::armse(&turned, &vicon_m[..n], 2)
        })
        .collect();
    let lo = per_turn.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = per_turn.iter().cloned().fold(0.0, f64::max);
    let mean = per_turn.iter().sum::<f64>() / 360.0;
    let b = info.best_error_m;
    Some(format!(
        "{}: PyShoe's alignment falls back to sample {FALLBACK_INDEX} (ours never {ALIGN_DIST_M} m out); by then \
         ours had moved {:.1e} m and Vicon's {:.1e} m, so its turn ({:+.0} deg) is noise's direction: \
         over every turn the ARMSE spans {lo:.4}..{hi:.4} m (ratio {:.2}..{:.2}), mean {mean:.4} m (ratio {:.2}); \
         PyShoe's rule gave {:.4} m (ratio {:.2})",
        info.trial,
        moved(&est),
        moved(vicon_m),
        s.yaw_rad.to_degrees(),
        lo / b,
        hi / b,
        mean / b,
        s.armse_m,
        s.armse_m / b
    ))
}

fn main() -> Result<(), String> {
    let all = trials::load_all()?;
    let o = options();
    let mut tsv = String::from("trial\tt_s\twalked_m\terror_deg\n");
    let mut series = Vec::new();
    println!("| trial | s | walked m | strides | heading at 0.8 m deg | stride heading RMS deg | drift deg/min | drift deg/100 m | turned deg | deg per turn | ours PyShoe-aligned m | least squares m | PyShoe best m | ratio | ZUPT yaw deg | ZUPT yaw deg/min | forward-only drift deg/min |");
    println!(
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    let (mut drifts, mut fwd_drifts, mut zupt_rates) = (Vec::new(), Vec::new(), Vec::new());
    let mut ratios = Vec::new();
    let mut lengths = Vec::new();
    let mut fallbacks = Vec::new();
    for t in &all {
        let mut uniform = t.data.recording.clone();
        if env_f("DT") == Some(1.0) {
            let n = uniform.len();
            let step = (uniform.t_s[n - 1] - uniform.t_s[0]) / (n - 1) as f64;
            let t0 = uniform.t_s[0];
            for (k, ts) in uniform.t_s.iter_mut().enumerate() {
                *ts = t0 + k as f64 * step;
            }
        }
        // GSCALE=x,y,z / ASCALE=x,y,z: the gyro's / accelerometer's samples multiplied per axis (a scale
        // error tried as the stride-length cause).
        for (name, v) in [
            ("GSCALE", uniform.gyr.as_mut()),
            ("ASCALE", uniform.acc.as_mut()),
        ] {
            let s: Vec<f64> = std::env::var(name)
                .ok()
                .map(|s| s.split(',').filter_map(|x| x.parse().ok()).collect())
                .unwrap_or_default();
            if let (3, Some(v)) = (s.len(), v) {
                for x in v.iter_mut() {
                    *x = nalgebra::Vector3::new(x.x * s[0], x.y * s[1], x.z * s[2]);
                }
            }
        }
        if let (Some(d), Some(acc)) = (env_f("ACCDELAY"), uniform.acc.as_mut()) {
            // The accelerometer read d samples later than the gyro (linear interpolation): acc'(k) = acc(k - d).
            let a = acc.clone();
            let n = a.len();
            for (k, v) in acc.iter_mut().enumerate() {
                let s = k as f64 - d;
                let j = s.floor();
                let fr = s - j;
                let at = |i: f64| a[(i.max(0.0) as usize).min(n - 1)];
                *v = at(j) * (1.0 - fr) + at(j + 1.0) * fr;
            }
        }
        if env_f("CLIPFIX") == Some(1.0) {
            if let Some(g) = uniform.gyr.as_mut() {
                unclip(g);
            }
        }
        if env_f("CLIPFIX") == Some(2.0) {
            if let Some(g) = uniform.gyr.as_mut() {
                let before = g.clone();
                unclip_ceiling(g);
                let changed = g.iter().zip(&before).filter(|(a, b)| a != b).count();
                eprintln!("{}: {} samples repaired", t.info.trial, changed);
            }
        }
        let rec = &uniform;
        let tr = track(rec, None, &o, &mut Silent).map_err(|e| e.to_string())?;
        // Stride length against Vicon's: the horizontal path between footfall midpoints, ours / Vicon's.
        let mids: Vec<usize> = tr.footfalls.iter().map(|r| (r.start + r.end) / 2).collect();
        let path = |p: &[nalgebra::Vector3<f64>]| {
            mids.windows(2)
                .map(|w| (p[w[1]] - p[w[0]]).xy().norm())
                .sum::<f64>()
        };
        let vicon_path = path(&t.data.vicon_m);
        if vicon_path > 1.0 {
            lengths.push(path(&tr.position_m) / vicon_path);
        }
        let h = heading::heading_report(&rec.t_s, &tr.position_m, &t.data.vicon_m, &tr.footfalls);
        let s = score(&tr.position_m, &t.data.vicon_m);
        let walked = h.strides.last().map_or(0.0, |s| s.walked_m);
        let ratio = s.armse_m / t.info.best_error_m;
        ratios.push(ratio);
        let minutes = (rec.t_s.last().copied().unwrap_or(0.0) - rec.t_s[0]) / 60.0;
        let zy = zupt_yaw_deg(rec, &tr.stance, &o);
        let fo = TrackOptions { smooth: false, ..o };
        let fwd = track(rec, None, &fo, &mut Silent).map_err(|e| e.to_string())?;
        let hf =
            heading::heading_report(&rec.t_s, &fwd.position_m, &t.data.vicon_m, &fwd.footfalls);
        drifts.push(h.drift_deg_per_min);
        fwd_drifts.push(hf.drift_deg_per_min);
        zupt_rates.push(zy / minutes);
        println!(
            "| {} | {:.0} | {:.1} | {} | {:+.2} | {:.2} | {:+.2} | {:+.2} | {:+.0} | {:+.2} | {:.4} | {:.4} | {:.3} | {:.2} | {:+.2} | {:+.2} | {:+.2} |",
            t.info.trial,
            rec.t_s.last().copied().unwrap_or(0.0),
            walked,
            h.strides.len(),
            h.at_align_deg,
            h.rms_deg,
            h.drift_deg_per_min,
            h.drift_deg_per_100m,
            h.strides.last().map_or(0.0, |s| s.turned_deg),
            h.per_turn_deg,
            s.armse_m,
            s.armse_least_squares_m,
            t.info.best_error_m,
            ratio,
            zy,
            zy / minutes,
            hf.drift_deg_per_min
        );
        for st in &h.strides {
            tsv.push_str(&format!(
                "{}\t{:.3}\t{:.3}\t{:.3}\n",
                t.info.trial, st.t_s, st.walked_m, st.error_deg
            ));
        }
        series.push((t.info.trial.clone(), h.strides));
        if let Some(line) = fallback_spread(&t.info, &tr.position_m, &t.data.vicon_m, &s) {
            fallbacks.push(line);
        }
    }
    let med_abs = |v: &[f64]| {
        let mut a: Vec<f64> = v
            .iter()
            .filter(|x| x.is_finite())
            .map(|x| x.abs())
            .collect();
        a.sort_by(f64::total_cmp);
        a.get(a.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let keep: Vec<usize> = (0..drifts.len())
        .filter(|&i| drifts[i].is_finite())
        .collect();
    let drifts: Vec<f64> = keep.iter().map(|&i| drifts[i]).collect();
    let zupt_rates: Vec<f64> = keep.iter().map(|&i| zupt_rates[i]).collect();
    let n = drifts.len() as f64;
    let (mx, my) = (
        zupt_rates.iter().sum::<f64>() / n,
        drifts.iter().sum::<f64>() / n,
    );
    let cov: f64 = zupt_rates
        .iter()
        .zip(&drifts)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum();
    let vx: f64 = zupt_rates.iter().map(|x| (x - mx).powi(2)).sum();
    let vy: f64 = drifts.iter().map(|y| (y - my).powi(2)).sum();
    println!(
        "median |drift| {:.2} deg/min (forward only {:.2}); median |ZUPT yaw| {:.2} deg/min; \
         correlation of ZUPT yaw rate with the drift {:+.2}",
        med_abs(&drifts),
        med_abs(&fwd_drifts),
        med_abs(&zupt_rates),
        cov / (vx * vy).sqrt()
    );
    ratios.sort_by(f64::total_cmp);
    println!(
        "in sample with these options: median ratio {:.2}, worst {:.2}",
        0.5 * (ratios[7] + ratios[8]),
        ratios[15]
    );
    for f in &fallbacks {
        println!("{f}");
    }
    lengths.sort_by(f64::total_cmp);
    println!(
        "stride path ours / Vicon's over the {} walks (footfall to footfall): median {:.4}, range {:.4}..{:.4}",
        lengths.len(),
        lengths[lengths.len() / 2],
        lengths[0],
        lengths[lengths.len() - 1]
    );
    if let Ok(p) = std::env::var("TSV") {
        std::fs::write(&p, tsv).map_err(|e| format!("{p}: {e}"))?;
    }
    if let Ok(p) = std::env::var("SVG") {
        std::fs::write(&p, svg(&series)).map_err(|e| format!("{p}: {e}"))?;
    }
    // The x-io walks with the gyro read as x-io's formats declare (point samples), as `imu-lab track`
    // and the page read them; `STAMP=0`: the filter's fallback (interval means).
    let xo = if env_f("STAMP") == Some(0.0) {
        o
    } else {
        o.declared_by(Some(imu_core::io::gyro_stamp::GyroStamp::Instant))
    }
    .with_full_scale(imu_core::io::import::Format::XioNgimu.gyro_full_scale_rad_s());
    xio(&xo)
}

/// The x-io walks: end point and, for the straight line, lateral deviation from its best straight line.
fn xio(o: &TrackOptions) -> Result<(), String> {
    for (name, xio_m) in trials::XIO_LOOPS {
        let rec = trials::xio_walk(name)?;
        let t = track(&rec, None, o, &mut Silent).map_err(|e| e.to_string())?;
        if env_f("STRIDES") == Some(1.0) {
            print_strides(&t);
        }
        println!(
            "x-io {name}: end point {:.3} m from the start (x-io {xio_m} m)",
            t.summary.end_to_start_m
        );
    }
    for name in [
        "straightLine_CalInertialAndMag.csv",
        "stairsAndCorridor_CalInertialAndMag.csv",
        "spiralStairs_CalInertialAndMag.csv",
    ] {
        let path = format!(
            "{}/../../tests/fixtures/xio-gait/{name}",
            env!("CARGO_MANIFEST_DIR")
        );
        let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
        let rec = imu_core::io::import::xio::read_cal_inertial_and_mag(&text)
            .map_err(|e| format!("{path}: {e}"))?
            .recording;
        let t = track(&rec, None, o, &mut Silent).map_err(|e| e.to_string())?;
        let (rms, max) = heading::lateral_deviation(&t.position_m);
        if env_f("MAGDIAG") == Some(1.0) {
            mag_diag(&rec, o)?;
        }
        if env_f("STRIDES") == Some(1.0) {
            print_strides(&t);
        }
        println!(
            "x-io {name}: {}; lateral deviation from the best straight line RMS {rms:.3} m, max {max:.3} m",
            t.summary
        );
    }
    Ok(())
}

/// What a panel plots along x: its name, unit, and the stride's value.
type Axis = (
    &'static str,
    &'static str,
    fn(&heading::StrideHeading) -> f64,
);

/// Heading error against time (top panel) and against the distance walked (bottom), one polyline per
/// trial, the same colour in both.
fn svg(series: &[(String, Vec<heading::StrideHeading>)]) -> String {
    let (w, ph, m) = (900.0, 360.0, 50.0);
    let emax = series
        .iter()
        .flat_map(|(_, s)| s.iter().map(|x| x.error_deg.abs()))
        .fold(1.0, f64::max)
        .min(30.0);
    let mut out = format!(
        "<svg xmlns='http://www.w3.org/2000/svg' width='{w}' height='{}' font-family='sans-serif' font-size='12'>\n\
         <rect width='100%' height='100%' fill='white'/>\n",
        2.0 * ph
    );
    let panels: [Axis; 2] = [
        ("time", "s", |p| p.t_s),
        ("distance walked", "m", |p| p.walked_m),
    ];
    for (row, (what, unit, at)) in panels.into_iter().enumerate() {
        let top = row as f64 * ph;
        let xmax = series
            .iter()
            .flat_map(|(_, s)| s.iter().map(at))
            .fold(1.0, f64::max);
        let x = |v: f64| m + (w - 2.0 * m) * v / xmax;
        let y = |e: f64| top + ph / 2.0 - (ph / 2.0 - m) * e.clamp(-emax, emax) / emax;
        out.push_str(&format!(
            "<line x1='{m}' y1='{0}' x2='{1}' y2='{0}' stroke='#888'/>\n\
             <text x='{m}' y='{2}'>stride heading error after PyShoe's alignment, deg (+-{emax:.1}) against {what} \
             (0-{xmax:.0} {unit}), 16 PyShoe trials</text>\n",
            y(0.0),
            w - m,
            top + 20.0
        ));
        for (i, (_, s)) in series.iter().enumerate() {
            let hue = (i * 360 / series.len().max(1)) as f64;
            let pts: Vec<String> = s
                .iter()
                .map(|p| format!("{:.1},{:.1}", x(at(p)), y(p.error_deg)))
                .collect();
            out.push_str(&format!(
                "<polyline fill='none' stroke='hsl({hue},70%,45%)' points='{}'/>\n",
                pts.join(" ")
            ));
        }
    }
    out.push_str("</svg>\n");
    out
}

/// Each still run's world-frame field (norm, dip, heading, heading scatter) with the forward filter's
/// attitude, against the start's.
fn mag_diag(rec: &imu_core::Recording, o: &TrackOptions) -> Result<(), String> {
    use imu_core::navigation::mag_heading::MagReference;
    use imu_core::navigation::stance_detector::{detect_stances, still_runs};
    let (acc, gyr) = (
        rec.acc().map_err(|e| e.to_string())?,
        rec.gyr().map_err(|e| e.to_string())?,
    );
    let mag = rec.mag.as_deref().ok_or("no magnetometer")?;
    let det = detect_stances(acc, gyr, &rec.t_s, &o.stance());
    let eo = imu_core::navigation::zupt_eskf::EskfOptions {
        noise: o.noise,
        ..Default::default()
    };
    let out = imu_core::navigation::zupt_eskf::run(
        &rec.t_s,
        acc,
        gyr,
        None,
        &det.still,
        &eo,
        &mut |_| true,
    )
    .ok_or("cancelled")?;
    for r in still_runs(&det.still) {
        let ms: Vec<MagReference> = r
            .clone()
            .filter_map(|k| MagReference::from_body(&out.orientation[k], &mag[k]))
            .collect();
        let n = ms.len().max(1) as f64;
        let norm = ms.iter().map(|m| m.norm_ut).sum::<f64>() / n;
        let dip = ms.iter().map(|m| m.dip_rad).sum::<f64>() / n;
        let h0 = ms.first().map_or(0.0, |m| m.heading_rad);
        let hs: Vec<f64> = ms.iter().map(|m| m.heading_rad).collect();
        let hmin = hs.iter().cloned().fold(f64::INFINITY, f64::min);
        let hmax = hs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        println!(
            "  still {:.2}-{:.2} s: |m| {norm:.2} uT, dip {:.2} deg, heading {:.1} deg (range {:.1})",
            rec.t_s[r.start],
            rec.t_s[r.end - 1],
            dip.to_degrees(),
            h0.to_degrees(),
            (hmax - hmin).to_degrees()
        );
    }
    Ok(())
}

/// Each stride's direction, deg, and the footfall's position, m (`STRIDES=1`).
fn print_strides(t: &imu_core::navigation::position::Track) {
    let mids: Vec<usize> = t.footfalls.iter().map(|r| (r.start + r.end) / 2).collect();
    for w in mids.windows(2) {
        let d = (t.position_m[w[1]] - t.position_m[w[0]]).xy();
        println!(
            "  stride at {:.1} s: {:+.1} deg, {:.2} m; at ({:.2}, {:.2})",
            t.t_s[w[1]],
            d.y.atan2(d.x).to_degrees(),
            d.norm(),
            t.position_m[w[1]].x,
            t.position_m[w[1]].y
        );
    }
}
