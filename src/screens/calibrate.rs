//! Calibrate screen: the guided flow in the thesis's order (fig. 5.1): magnetometer, then gyrometer (which
//! uses the calibrated magnetometer, Eq. 5.21-5.27), then accelerometer (which uses the calibrated gyrometer,
//! Eq. 5.28-5.30), then save to the library.
//!
//! Each step: what to do with the board (and a button that makes the simulated board do it), Record / Stop,
//! live guidance (magnetometer: the 3D scatter with sphere coverage; accelerometer: the still poses captured
//! so far), then Solve in the worker with progress and Cancel, `thesis` and `improved` side by side, the
//! parameters and quality numbers, before/after plots, and "Use this result" into the calibration being built.

use std::sync::Arc;

use imu_core::calibration::{CalibrationSet, Method, SensorCalibration, SensorKind};
use imu_core::Recording;
use leptos::html::Canvas;
use leptos::prelude::*;
use nalgebra::{UnitQuaternion, Vector3};

use super::calibrate_jobs::{job_for, outcome_of, Outcome};
use super::library::open_library;
use super::shared_worker::worker;
use crate::plot::canvas::ScatterCanvas;
use crate::plot::{
    decimate, draw_scatter, draw_series, Coverage, Layer, LayerStyle, PlotCanvas, PointSet,
    ScatterSpec, SeriesSpec, View3d,
};
use crate::state::{use_app_state, Motion};
use crate::worker::{RecordingData, WorkerClient};

pub use super::calibrate_jobs::FIELD_UT;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Step {
    Mag,
    Gyr,
    Acc,
    Save,
}

impl Step {
    fn kind(self) -> Option<SensorKind> {
        match self {
            Step::Mag => Some(SensorKind::Magnetometer),
            Step::Gyr => Some(SensorKind::Gyrometer),
            Step::Acc => Some(SensorKind::Accelerometer),
            Step::Save => None,
        }
    }
}

/// Results of both methods for one sensor: index 0 = thesis, 1 = improved.
type Results = [Option<Result<Arc<Outcome>, String>>; 2];

fn method_index(m: Method) -> usize {
    match m {
        Method::Thesis => 0,
        Method::Improved => 1,
    }
}

/// The magnetometer vector propagated by the gyrometer from the measured (calibrated) one, restarted every
/// `restart_s` seconds: m[k] = R(w dt)^T m[k-1] (the body turns by w dt, a fixed field turns the other way;
/// Eq. 5.21 with S_g = I). Returns (propagated, measured), uT.
pub fn gyro_propagated_mag(
    rec: &Recording,
    gyr: &[Vector3<f64>],
    mag: &[Vector3<f64>],
    restart_s: f64,
) -> Vec<[f64; 3]> {
    let n = rec.len().min(gyr.len()).min(mag.len());
    let mut out = Vec::with_capacity(n);
    let mut m = Vector3::zeros();
    let mut t_start = f64::NEG_INFINITY;
    for i in 0..n {
        if rec.t_s[i] - t_start >= restart_s {
            t_start = rec.t_s[i];
            m = mag[i];
        } else {
            let dt = rec.t_s[i] - rec.t_s[i - 1];
            let w = (gyr[i] + gyr[i - 1]) * 0.5;
            m = UnitQuaternion::from_scaled_axis(-w * dt) * m;
        }
        out.push([m.x, m.y, m.z]);
    }
    out
}

fn arrays(v: &[Vector3<f64>]) -> Vec<[f64; 3]> {
    v.iter().map(|p| [p.x, p.y, p.z]).collect()
}

/// The parameter table of a sensor calibration: T (or K, S_g), bias, and its quality numbers.
fn params_view(cal: &SensorCalibration, o: &Outcome) -> impl IntoView {
    let t = cal.model.t;
    let b = cal.model.bias;
    let unit = cal.kind.unit();
    let quality: Vec<(String, f64)> = cal
        .meta
        .quality
        .iter()
        .map(|(k, v)| (k.clone(), *v))
        .collect();
    view! {
        <div class="params">
            <table class="matrix">
                <caption>"T (measured = T true + bias)"</caption>
                {(0..3).map(|r| view! { <tr>{(0..3).map(|c| view! { <td>{format!("{:.4}", t[(r, c)])}</td> }).collect_view()}</tr> }).collect_view()}
            </table>
            <table class="matrix">
                <caption>{format!("bias ({unit})")}</caption>
                {(0..3).map(|r| view! { <tr><td>{format!("{:.4}", b[r])}</td></tr> }).collect_view()}
            </table>
            <table class="numbers">
                <tr><td>"samples"</td><td>{cal.meta.samples}</td></tr>
                <tr><td>"passes"</td><td>{o.passes}</td></tr>
                {quality.into_iter().map(|(k, v)| view! { <tr><td>{k}</td><td>{format!("{v:.4}")}</td></tr> }).collect_view()}
            </table>
            <p class="method-note">{cal.meta.method.clone()}</p>
        </div>
    }
}

#[component]
pub fn CalibrateScreen() -> impl IntoView {
    let state = use_app_state();
    let (step, set_step) = signal(Step::Mag);
    let client = StoredValue::new_local(None::<WorkerClient>);
    let results: [RwSignal<Results>; 3] = std::array::from_fn(|_| RwSignal::new([None, None]));
    let progress = RwSignal::new(None::<(f64, String)>);
    let running = RwSignal::new(false);
    let (solve_error, set_solve_error) = signal(None::<String>);
    let (notice, set_notice) = signal(None::<String>);

    let results_of = move |k: SensorKind| match k {
        SensorKind::Magnetometer => results[0],
        SensorKind::Gyrometer => results[1],
        SensorKind::Accelerometer => results[2],
    };

    // Solve one or both methods for the current step, one after the other in the worker.
    let solve = move |methods: Vec<Method>| {
        let Some(kind) = step.get_untracked().kind() else {
            return;
        };
        let rec = state.recording.with_value(|r| r.clone());
        if rec.is_empty() {
            set_solve_error.set(Some(
                "the recording is empty: press Record, do the motion, press Stop, then Solve"
                    .into(),
            ));
            return;
        }
        let c = match worker(client) {
            Ok(c) => c,
            Err(e) => {
                set_solve_error.set(Some(e));
                return;
            }
        };
        set_solve_error.set(None);
        running.set(true);
        let draft = state.draft.get_untracked();
        let data = Arc::new(RecordingData::from(&rec));
        let target = results_of(kind);
        leptos::task::spawn_local(async move {
            let n = methods.len();
            for (i, method) in methods.into_iter().enumerate() {
                let job = job_for(kind, method, &data, &draft);
                let label = format!("{} {}", method.as_str(), kind.name());
                progress.set(Some((i as f64 / n as f64, format!("{label}: starting"))));
                let r = match job {
                    Err(e) => Err(e),
                    Ok(job) => {
                        let l = label.clone();
                        c.run(job, move |f, stage| {
                            progress.set(Some(((i as f64 + f) / n as f64, format!("{l}: {stage}"))))
                        })
                        .await
                        .map_err(|e| e.to_string())
                        .and_then(|res| outcome_of(kind, res))
                    }
                };
                let cancelled = matches!(&r, Err(e) if e.contains("cancelled"));
                // The improved result (or the first one) goes straight into the calibration to save;
                // "Use this result" switches to the other method.
                if let Ok(o) = &r {
                    if method == Method::Improved
                        || state.draft.with_untracked(|d| d.get(kind).is_none())
                    {
                        let cal = o.calibration.clone();
                        state.draft.update(|d| d.set(cal));
                    }
                }
                target.update(|t| t[method_index(method)] = Some(r.map(Arc::new)));
                if cancelled {
                    break;
                }
            }
            progress.set(None);
            running.set(false);
        });
    };
    let cancel = move |_| {
        if let Some(c) = client.get_value() {
            if let Err(e) = c.cancel() {
                set_solve_error.set(Some(e.to_string()));
            }
        }
    };
    let use_result = move |kind: SensorKind, m: Method| {
        let r = results_of(kind).get_untracked();
        if let Some(Ok(o)) = &r[method_index(m)] {
            let cal = o.calibration.clone();
            state.draft.update(|d| d.set(cal));
            set_notice.set(Some(format!(
                "the {} {} result is in the calibration to save",
                m.as_str(),
                kind.name()
            )));
        }
    };

    let record = move |_| {
        if state.recording_on.get_untracked() {
            state.stop_recording();
        } else {
            state.start_recording();
        }
    };

    // --- Magnetometer: live scatter with coverage, then before/after. ---
    let live_scatter = NodeRef::<Canvas>::new();
    let live_view = RwSignal::new(View3d::default());
    let live_quality = RwSignal::new(None::<super::calibrate_jobs::LiveMagQuality>);
    let last_fit = StoredValue::new(0.0f64);
    let live_centers = StoredValue::new(super::calibrate_jobs::region_centers());
    Effect::new(move |_| {
        state.frame.track();
        let view = live_view.get();
        if step.get() != Step::Mag {
            return;
        }
        let Some(canvas) = live_scatter.get() else {
            return;
        };
        let pts: Vec<Vector3<f64>> = state
            .live
            .with_value(|l| l.recent_mag.iter().copied().collect());
        // Refit the quick live quality about once a second (main thread, a few hundred points).
        let now = js_sys::Date::now();
        if now - last_fit.get_value() > 1000.0 && pts.len() >= 50 {
            last_fit.set_value(now);
            live_quality.set(super::calibrate_jobs::live_mag_quality(&pts, FIELD_UT));
        }
        let q = live_quality.get_untracked();
        let centers = live_centers.get_value();
        let (sets, spec_center, radius, coverage);
        match &q {
            Some(q) => {
                sets = [PointSet {
                    name: "recent samples, quick-fit calibrated",
                    color: "rgba(31,119,180,0.55)",
                    points: &q.calibrated,
                }];
                spec_center = Vector3::zeros();
                radius = Some(FIELD_UT);
                coverage = Some(Coverage {
                    centers: &centers,
                    covered: &q.quality.coverage,
                });
            }
            None => {
                sets = [PointSet {
                    name: "recent raw samples (fitting...)",
                    color: "rgba(120,120,120,0.55)",
                    points: &pts,
                }];
                spec_center =
                    pts.iter().fold(Vector3::zeros(), |s, p| s + p) / pts.len().max(1) as f64;
                radius = None;
                coverage = None;
            }
        }
        let spec = ScatterSpec {
            sets: &sets,
            center: spec_center,
            sphere_radius: radius,
            coverage,
            unit: "uT",
        };
        let _ = draw_scatter(&canvas, &spec, &view, 4000);
    });

    let mag_after = NodeRef::<Canvas>::new();
    let after_view = RwSignal::new(View3d::default());
    let mag_pick = RwSignal::new(Method::Improved);
    Effect::new(move |_| {
        let view = after_view.get();
        let r = results[0].get();
        let m = mag_pick.get();
        state.recording_version.track();
        let Some(canvas) = mag_after.get() else {
            return;
        };
        let o = r[method_index(m)]
            .clone()
            .or_else(|| r.iter().flatten().next().cloned());
        let Some(Ok(o)) = o else { return };
        let raw: Vec<Vector3<f64>> = state
            .recording
            .with_value(|r| r.mag.clone().unwrap_or_default());
        let corrected = o.calibration.model.correct_all(&raw);
        let sets = [
            PointSet {
                name: "raw (before)",
                color: "rgba(150,150,150,0.6)",
                points: &raw,
            },
            PointSet {
                name: "calibrated (after)",
                color: "rgba(31,119,180,0.8)",
                points: &corrected,
            },
        ];
        let centers = super::calibrate_jobs::region_centers();
        let coverage = o.mag_quality.as_ref().map(|q| Coverage {
            centers: &centers,
            covered: &q.coverage,
        });
        let spec = ScatterSpec {
            sets: &sets,
            center: Vector3::zeros(),
            sphere_radius: Some(FIELD_UT),
            coverage,
            unit: "uT",
        };
        let _ = draw_scatter(&canvas, &spec, &view, 3000);
    });

    // --- Gyrometer: propagated vs measured magnetometer vector, before and after (figs 6.14-6.16). ---
    let gyr_before = NodeRef::<Canvas>::new();
    let gyr_after = NodeRef::<Canvas>::new();
    let gyr_pick = RwSignal::new(Method::Improved);
    Effect::new(move |_| {
        let r = results[1].get();
        let m = gyr_pick.get();
        let draft = state.draft.get();
        state.recording_version.track();
        let (Some(cb), Some(ca)) = (gyr_before.get(), gyr_after.get()) else {
            return;
        };
        let o = r[method_index(m)]
            .clone()
            .or_else(|| r.iter().flatten().next().cloned())
            .and_then(|x| x.ok());
        state.recording.with_value(|rec| {
            let (Some(g), Some(mm)) = (rec.gyr.as_ref(), rec.mag.as_ref()) else {
                return;
            };
            let mag_cal = match &draft.magnetometer {
                Some(c) => c.model.correct_all(mm),
                None => mm.clone(),
            };
            let measured = decimate(&rec.t_s, &arrays(&mag_cal), 600);
            let draw = |canvas: &web_sys::HtmlCanvasElement, title: &str, gyr: &[Vector3<f64>]| {
                let p = decimate(&rec.t_s, &gyro_propagated_mag(rec, gyr, &mag_cal, 5.0), 600);
                let spec = SeriesSpec {
                    title,
                    unit: "uT",
                    channels: ["x", "y", "z"],
                    x_range: None,
                };
                let _ = draw_series(
                    canvas,
                    &spec,
                    &[
                        Layer {
                            name: "measured",
                            style: LayerStyle::Faint,
                            buckets: &measured,
                        },
                        Layer {
                            name: "gyro-propagated",
                            style: LayerStyle::Solid,
                            buckets: &p,
                        },
                    ],
                );
            };
            draw(
                &cb,
                "Before: raw gyrometer propagates the magnetometer vector",
                g,
            );
            if let Some(o) = o {
                let corrected = o.calibration.model.correct_all(g);
                draw(&ca, "After: calibrated gyrometer", &corrected);
            }
        });
    });

    // --- Accelerometer: still poses captured, and |a| before/after. ---
    let poses = RwSignal::new(Vec::<super::calibrate_jobs::PoseTick>::new());
    let last_detect = StoredValue::new(0.0f64);
    Effect::new(move |_| {
        state.frame.track();
        state.recording_version.track();
        if step.get() != Step::Acc {
            return;
        }
        let now = js_sys::Date::now();
        if now - last_detect.get_value() < 500.0 {
            return;
        }
        last_detect.set_value(now);
        let p = state
            .recording
            .with_value(super::calibrate_jobs::detect_poses);
        poses.set(p);
    });
    let acc_plot = NodeRef::<Canvas>::new();
    let acc_pick = RwSignal::new(Method::Improved);
    Effect::new(move |_| {
        let r = results[2].get();
        let m = acc_pick.get();
        state.recording_version.track();
        let Some(canvas) = acc_plot.get() else { return };
        let o = r[method_index(m)]
            .clone()
            .or_else(|| r.iter().flatten().next().cloned())
            .and_then(|x| x.ok());
        state.recording.with_value(|rec| {
            let Some(a) = rec.acc.as_ref() else { return };
            let before: Vec<[f64; 1]> = a.iter().map(|v| [v.norm()]).collect();
            let b = decimate(&rec.t_s, &before, 600);
            let after = o.map(|o| {
                o.calibration
                    .model
                    .correct_all(a)
                    .iter()
                    .map(|v| [v.norm()])
                    .collect::<Vec<_>>()
            });
            let aft = after
                .map(|x| decimate(&rec.t_s, &x, 600))
                .unwrap_or_default();
            let spec = SeriesSpec {
                title: "Norm of the accelerometer, before (pale) and after: 1 g when still",
                unit: "m/s^2",
                channels: ["|a|"],
                x_range: None,
            };
            let _ = draw_series(
                &canvas,
                &spec,
                &[
                    Layer {
                        name: "before",
                        style: LayerStyle::Faint,
                        buckets: &b,
                    },
                    Layer {
                        name: "after",
                        style: LayerStyle::Solid,
                        buckets: &aft,
                    },
                ],
            );
        });
    });

    // --- Save. ---
    let (save_name, set_save_name) = signal(String::from("my board"));
    let save = move |_| {
        let mut set: CalibrationSet = state.draft.get_untracked();
        set.name = save_name.get_untracked().trim().to_string();
        if set.magnetometer.is_none() && set.gyrometer.is_none() && set.accelerometer.is_none() {
            set_solve_error.set(Some(
                "nothing to save yet: solve at least one sensor and press \"Use this result\""
                    .into(),
            ));
            return;
        }
        match open_library().and_then(|mut l| l.save(&set)) {
            Ok(id) => {
                state.library_version.update(|v| *v += 1);
                set_solve_error.set(None);
                set_notice.set(Some(format!(
                    "saved as {id} ({}); select it in the Library to apply it to the live data",
                    set.name
                )));
            }
            Err(e) => set_solve_error.set(Some(e.to_string())),
        }
    };

    let step_button = move |s: Step, label: &'static str, id: &'static str| {
        view! {
            <button id=id class="step" class:current=move || step.get() == s
                aria-current=move || (step.get() == s).then_some("step")
                on:click=move |_| set_step.set(s)>{label}</button>
        }
    };
    let motion_button = move |m: Motion, label: &'static str| {
        view! {
            <button class="small" title="Make the simulated board do this motion" on:click=move |_| state.motion.set(m)>{label}</button>
        }
    };
    let capture_bar = move || {
        view! {
            <div class="toolbar capture">
                <button id="calibrate-record" class:recording=move || state.recording_on.get() on:click=record>
                    {move || if state.recording_on.get() { "Stop" } else { "Record" }}
                </button>
                <span id="calibrate-samples">{move || format!("{} samples recorded", state.recording_len.get())}</span>
            </div>
        }
    };
    let solve_bar = move || {
        view! {
            <div class="toolbar solve">
                <button id="solve-both" disabled=move || running.get() on:click=move |_| solve(vec![Method::Thesis, Method::Improved])>"Solve: thesis and improved"</button>
                <button id="solve-improved" disabled=move || running.get() on:click=move |_| solve(vec![Method::Improved])>"Solve: improved only"</button>
                <button id="solve-thesis" disabled=move || running.get() on:click=move |_| solve(vec![Method::Thesis])>"Solve: thesis only"</button>
                {move || progress.get().map(|(f, stage)| view! {
                    <span class="progress">
                        <progress id="solve-progress" max="1" value=f></progress>
                        <span class="stage">{format!("{:.0}% {stage}", f * 100.0)}</span>
                        <button id="solve-cancel" on:click=cancel>"Cancel"</button>
                    </span>
                })}
            </div>
        }
    };
    let results_view = move |kind: SensorKind| {
        let r = results_of(kind);
        view! {
            <div class="side-by-side">
                {[Method::Thesis, Method::Improved].into_iter().map(|m| view! {
                    <div class="result" data-method=m.as_str()>
                        <h4>{format!("{} method", m.as_str())}</h4>
                        {move || match r.get()[method_index(m)].clone() {
                            None => view! { <p class="hint">"not solved yet"</p> }.into_any(),
                            Some(Err(e)) => view! { <p class="error" role="alert">{e}</p> }.into_any(),
                            Some(Ok(o)) => view! {
                                <div class="solved">
                                    {params_view(&o.calibration, &o)}
                                    <button class="use-result" on:click=move |_| use_result(kind, m)>"Use this result"</button>
                                </div>
                            }.into_any(),
                        }}
                    </div>
                }).collect_view()}
            </div>
        }
    };
    let pick = move |sig: RwSignal<Method>| {
        view! {
            <label>"show after-plot for "
                <select on:change=move |ev| sig.set(if event_target_value(&ev) == "thesis" { Method::Thesis } else { Method::Improved })>
                    <option value="improved" selected=true>"improved"</option>
                    <option value="thesis">"thesis"</option>
                </select>
            </label>
        }
    };

    let mag_numbers = move || {
        live_quality.get().map(|q| {
            let q = q.quality;
            view! {
                <table class="numbers" id="mag-live-quality">
                    <tr><td>"gaps"</td><td>{format!("{:.1} %", q.gaps_pct)}</td></tr>
                    <tr><td>"variance (spread)"</td><td>{format!("{:.1} %", q.spread_pct)}</td></tr>
                    <tr><td>"wobble"</td><td>{format!("{:.1} %", q.wobble_pct)}</td></tr>
                    <tr><td>"fit error"</td><td>{format!("{:.1} %", q.fit_error_pct)}</td></tr>
                    <tr><td>"sphere regions covered"</td><td>{format!("{} / {}", q.coverage.iter().filter(|c| **c).count(), q.coverage.len())}</td></tr>
                </table>
            }
        })
    };

    view! {
        <section class="screen calibrate">
            <h2>"Calibrate"</h2>
            <nav class="steps">
                {step_button(Step::Mag, "1. Magnetometer", "step-mag")}
                {step_button(Step::Gyr, "2. Gyrometer", "step-gyr")}
                {step_button(Step::Acc, "3. Accelerometer", "step-acc")}
                {step_button(Step::Save, "4. Save", "step-save")}
            </nav>
            {move || notice.get().map(|n| view! { <p class="notice" id="calibrate-notice">{n}</p> })}
            {move || solve_error.get().map(|e| view! { <p class="error" role="alert" id="calibrate-error">{e}</p> })}
            {move || match step.get() {
                Step::Mag => view! {
                    <div class="step-body" id="step-body-mag">
                        <p>"Tumble the board slowly through every orientation, away from iron and electronics, until the sphere "
                           "regions are all green and the gaps are below 10 %. "
                           {motion_button(Motion::Tumble, "Simulated board: tumble")}</p>
                        {capture_bar()}
                        <div class="row">
                            <ScatterCanvas id="mag-live-scatter" node_ref=live_scatter view=live_view />
                            {mag_numbers}
                        </div>
                        {solve_bar()}
                        {results_view(SensorKind::Magnetometer)}
                        {pick(mag_pick)}
                        <ScatterCanvas id="mag-before-after" node_ref=mag_after view=after_view />
                    </div>
                }.into_any(),
                Step::Gyr => view! {
                    <div class="step-body" id="step-body-gyr">
                        <p>"Rotate the board about all three axes, at various speeds, with the calibrated magnetometer from step 1 "
                           "as the reference (Eq. 5.21-5.27): the gyro-propagated vector should follow the measured one. "
                           {motion_button(Motion::Rotations, "Simulated board: rotations")}</p>
                        {move || state.draft.get().magnetometer.is_none().then(|| view! {
                            <p class="warning">"No magnetometer result is in use yet: solve step 1 and press \"Use this result\" first."</p>
                        })}
                        {capture_bar()}
                        {solve_bar()}
                        {results_view(SensorKind::Gyrometer)}
                        {pick(gyr_pick)}
                        <PlotCanvas id="gyr-before" node_ref=gyr_before />
                        <PlotCanvas id="gyr-after" node_ref=gyr_after />
                    </div>
                }.into_any(),
                Step::Acc => view! {
                    <div class="step-body" id="step-body-acc">
                        <p>"Hold the board still in one pose for two seconds, turn it to another pose, hold still again... "
                           "Each still pose is ticked off below. "
                           {motion_button(Motion::StaticPoses, "Simulated board: still poses")}</p>
                        {capture_bar()}
                        <div class="poses" id="acc-poses">
                            {move || {
                                let p = poses.get();
                                let distinct = p.iter().filter(|t| t.distinct).count();
                                let (thesis, improved) = super::calibrate_jobs::POSES_NEEDED;
                                let more = |need: usize| if distinct >= need { "enough".to_string() } else { format!("{} more", need - distinct) };
                                view! {
                                    <p id="acc-pose-count">{format!(
                                        "{distinct} distinct still poses captured: thesis method needs {thesis} ({}), improved needs {improved} ({})",
                                        more(thesis), more(improved))}</p>
                                    <ul>{p.into_iter().map(|t| view! {
                                        <li class:distinct=t.distinct>{format!("{} {:.1} s still, a = ({:.2}, {:.2}, {:.2}) m/s^2",
                                            if t.distinct { "[x]" } else { "[=]" }, t.duration_s, t.mean_acc.x, t.mean_acc.y, t.mean_acc.z)}</li>
                                    }).collect_view()}</ul>
                                }
                            }}
                        </div>
                        {solve_bar()}
                        {results_view(SensorKind::Accelerometer)}
                        {pick(acc_pick)}
                        <PlotCanvas id="acc-before-after" node_ref=acc_plot />
                    </div>
                }.into_any(),
                Step::Save => view! {
                    <div class="step-body" id="step-body-save">
                        <p>"The calibration to save holds: "
                            {move || {
                                let d = state.draft.get();
                                let parts: Vec<&str> = [("magnetometer", d.magnetometer.is_some()), ("gyrometer", d.gyrometer.is_some()), ("accelerometer", d.accelerometer.is_some())]
                                    .into_iter().filter(|(_, on)| *on).map(|(n, _)| n).collect();
                                if parts.is_empty() { "nothing yet".to_string() } else { parts.join(", ") }
                            }}</p>
                        <label>"Name "<input id="save-name" prop:value=save_name on:input=move |ev| set_save_name.set(event_target_value(&ev)) /></label>
                        <label>"Board "<input prop:value=move || state.draft.get().board on:input=move |ev| { let b = event_target_value(&ev); state.draft.update(|d| d.board = b) } /></label>
                        <button id="save-calibration" on:click=save>"Save to the library"</button>
                    </div>
                }.into_any(),
            }}
        </section>
    }
}
