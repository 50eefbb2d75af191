//! The position throughput cases, shared by the native bench (`benches/position.rs`) and its wasm twin
//! (`tests/wasm_bench_position.rs`, headless Chromium): the stance detector, the zero-velocity filter
//! forward only and with the RTS smoother, the whole `track` facade (smoothed and forward) and the thesis
//! pipeline on one x-io NGIMU walk, each checked for a full-length
//! result so the number is for correct work. `run` returns the table as text, in samples/s and times
//! real time at 200 Hz (goal for the filter: at least 1000 x).

use imu_core::navigation::position::{track, TrackMethod, TrackOptions};
use imu_core::navigation::stance_detector::{detect_stance, StanceOptions};
use imu_core::navigation::zupt_eskf::{run as run_filter, EskfOptions};
use imu_core::{Recording, Silent};

#[path = "clock.rs"]
mod clock;
use clock::now_ms;

/// Best time of `reps` runs of `f`, ms, each run timing `inner` calls together (the browser clock ticks in
/// whole milliseconds); also the last check value `f` returned.
fn best_ms<F: FnMut() -> usize>(reps: usize, inner: usize, mut f: F) -> (f64, usize) {
    let mut best = f64::INFINITY;
    let mut check = 0;
    for _ in 0..reps {
        let t0 = now_ms();
        for _ in 0..inner {
            check = f();
        }
        best = best.min((now_ms() - t0) / inner as f64);
    }
    (best, check)
}

/// Times every stage on `rec` (`label` names it in the title) and returns the table.
pub fn run(rec: &Recording, label: &str, reps: usize, inner: usize) -> String {
    let (acc, gyr) = (
        rec.acc().expect("accelerometer"),
        rec.gyr().expect("gyrometer"),
    );
    let n = rec.len();
    let rate = rec.sample_rate_hz().expect("a sample rate");
    let stance = detect_stance(acc, gyr, rate, &StanceOptions::default());
    let mut out = format!("imu-core position throughput ({label}: {n} samples)\n");
    out.push_str("| stage | ms | samples/s | x real time @200 Hz |\n|---|---:|---:|---:|\n");
    let mut row = |name: &str, (ms, check): (f64, usize), expect_at_least: usize| {
        assert!(
            check >= expect_at_least,
            "{name}: {check} < {expect_at_least}"
        );
        let sps = n as f64 / (ms.max(1e-6) / 1e3);
        out.push_str(&format!(
            "| {name} | {ms:.3} | {sps:.0} | {:.0} |\n",
            sps / 200.0
        ));
    };
    let t = best_ms(reps, inner, || {
        detect_stance(acc, gyr, rate, &StanceOptions::default())
            .iter()
            .filter(|s| **s)
            .count()
    });
    row("stance detector (SHOE, W = 5)", t, n / 4);
    let t = best_ms(reps, inner, || {
        run_filter(
            &rec.t_s,
            acc,
            gyr,
            None,
            &stance,
            &EskfOptions::default(),
            &mut |_| true,
        )
        .map_or(0, |o| o.position_m.len())
    });
    row("ZUPT error-state filter (15 states), forward only", t, n);
    let smooth = EskfOptions {
        smooth: true,
        ..EskfOptions::default()
    };
    let t = best_ms(reps, inner, || {
        run_filter(&rec.t_s, acc, gyr, None, &stance, &smooth, &mut |_| true)
            .map_or(0, |o| o.position_m.len() * usize::from(o.smoothed))
    });
    row("ZUPT filter + RTS smoother (forward-backward)", t, n);
    for (name, method, smooth) in [
        (
            "track(): adaptive detector + smoothed filter + summary (default)",
            TrackMethod::Zupt,
            true,
        ),
        (
            "track(): adaptive detector + forward filter + summary",
            TrackMethod::Zupt,
            false,
        ),
        ("track(): thesis pipeline", TrackMethod::Thesis, true),
    ] {
        let opts = TrackOptions {
            method,
            smooth,
            ..TrackOptions::default()
        };
        let t = best_ms(reps, inner, || {
            track(rec, None, &opts, &mut Silent).map_or(0, |t| t.position_m.len())
        });
        row(name, t, n);
    }
    if rec.mag.is_some() {
        // With the recording's magnetometer: one field judgement per stance and its heading updates.
        let opts = TrackOptions {
            magnetometer: Some(true),
            ..TrackOptions::default()
        };
        let t = best_ms(reps, inner, || {
            track(rec, None, &opts, &mut Silent).map_or(0, |t| t.position_m.len())
        });
        row(
            "track(): default + magnetometer heading updates (per stance, gated)",
            t,
            n,
        );
    }
    out
}
