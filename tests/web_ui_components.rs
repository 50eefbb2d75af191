//! Component tests of the screens (wasm-bindgen-test in headless Chromium): mount a screen into a fresh
//! `<div>` with its own app state, click, and check the DOM changed as a user would see it.
//!
//! Run: `CHROMEDRIVER=/usr/bin/chromedriver cargo test --target wasm32-unknown-unknown --test web_ui_components`.
#![cfg(target_arch = "wasm32")]

mod common;

use common::sleep;
use imu_core::calibration::{
    CalibrationMeta, CalibrationSet, SensorCalibration, SensorKind, SensorModel,
};
use imu_core::{Recording, Sample};
use imu_lab_web::plot::{LayerStyle, LiveLayer, LivePlot, MinMaxBuffer};
use imu_lab_web::screens::calibrate::CalibrateScreen;
use imu_lab_web::screens::library::{open_library, LibraryScreen};
use imu_lab_web::screens::live::LiveScreen;
use imu_lab_web::screens::position::PositionScreen;
use imu_lab_web::state::AppState;
use leptos::prelude::*;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

/// Mounts `f` with a fresh app state into a new div; returns the div and the state.
fn mount<V: IntoView + 'static>(
    f: impl FnOnce() -> V + 'static,
) -> (web_sys::HtmlElement, AppState) {
    let doc = web_sys::window().unwrap().document().unwrap();
    let div: web_sys::HtmlElement = doc.create_element("div").unwrap().dyn_into().unwrap();
    doc.body().unwrap().append_child(&div).unwrap();
    let state = AppState::new();
    let el = div.clone();
    let handle = leptos::mount::mount_to(el, move || {
        provide_context(state);
        state.start_frame_loop();
        f()
    });
    handle.forget();
    (div, state)
}

fn find(root: &web_sys::HtmlElement, sel: &str) -> web_sys::HtmlElement {
    root.query_selector(sel)
        .unwrap()
        .unwrap_or_else(|| {
            panic!(
                "no element {sel} in {}",
                root.inner_html().chars().take(400).collect::<String>()
            )
        })
        .dyn_into()
        .unwrap()
}

fn text(root: &web_sys::HtmlElement, sel: &str) -> String {
    find(root, sel).text_content().unwrap_or_default()
}

fn sample(t: f64, acc: Vector3<f64>) -> Sample {
    Sample {
        t_s: t,
        acc: Some(acc),
        gyr: Some(Vector3::zeros()),
        mag: Some(Vector3::new(20.0, 5.0 * t.sin(), -45.0)),
        temp_c: Some(24.0 + 0.1 * t),
    }
}

/// Non-white pixels of a canvas.
fn inked(canvas: &web_sys::HtmlElement) -> usize {
    let c: web_sys::HtmlCanvasElement = canvas.clone().dyn_into().unwrap();
    let ctx: web_sys::CanvasRenderingContext2d =
        c.get_context("2d").unwrap().unwrap().dyn_into().unwrap();
    let data = ctx
        .get_image_data(0 as _, 0 as _, c.width() as _, c.height() as _)
        .unwrap()
        .data();
    data.chunks(4)
        .filter(|p| p[3] > 0 && (p[0] < 240 || p[1] < 240 || p[2] < 240))
        .count()
}

#[wasm_bindgen_test]
async fn live_record_stop_and_plots() {
    let (root, state) = mount(|| view! { <LiveScreen /> });
    sleep(50).await;
    let button = find(&root, "#record");
    assert_eq!(button.text_content().unwrap(), "Record");
    button.click();
    sleep(30).await;
    assert_eq!(find(&root, "#record").text_content().unwrap(), "Stop");
    let batch: Vec<Sample> = (0..500)
        .map(|i| sample(i as f64 * 0.002, Vector3::new(0.0, 0.0, 9.81)))
        .collect();
    state.ingest(&batch);
    sleep(120).await;
    assert!(
        text(&root, "#recording-info").contains("500 samples"),
        "{}",
        text(&root, "#recording-info")
    );
    find(&root, "#record").click();
    sleep(30).await;
    assert_eq!(find(&root, "#record").text_content().unwrap(), "Record");
    assert_eq!(state.recording.with_value(|r| r.len()), 500);
    // The animation frame redrew the plots from the buffers.
    for id in ["#live-acc", "#live-gyr", "#live-mag", "#live-temp"] {
        let n = inked(&find(&root, id));
        assert!(n > 500, "{id}: {n} inked pixels");
    }
}

/// The app's messages (shown on every screen): a repeat is one line with its count; a topic's lines clear
/// when its cause is gone; a line can be dismissed.
#[wasm_bindgen_test]
async fn messages_fold_repeats_and_clear_by_cause() {
    use imu_lab_web::messages::Topic;
    let (root, state) = mount(|| view! { <imu_lab_web::app::Messages /> });
    sleep(20).await;
    state.message("board: MPU-9250 found");
    for _ in 0..3 {
        state.message_about(
            Topic::Recording,
            "a sample was left out of the recording: timestamps must be strictly increasing",
        );
    }
    sleep(30).await;
    let list = find(&root, "#board-messages");
    assert_eq!(list.get_attribute("aria-live").as_deref(), Some("polite"));
    assert_eq!(list.child_element_count(), 2, "{}", list.inner_html());
    assert!(text(&root, "#board-messages").contains("MPU-9250 found"));
    assert!(
        text(&root, "#board-messages").contains("strictly increasing (3 times)"),
        "{}",
        text(&root, "#board-messages")
    );
    // A new recording clears the recording's messages.
    state.start_recording();
    sleep(30).await;
    assert_eq!(find(&root, "#board-messages").child_element_count(), 1);
    find(&root, "#board-messages li button.dismiss").click();
    sleep(30).await;
    assert_eq!(find(&root, "#board-messages").child_element_count(), 0);
}

/// A detached 640 x 200 canvas, like a Live plot's.
fn canvas() -> web_sys::HtmlCanvasElement {
    let doc = web_sys::window().unwrap().document().unwrap();
    let c: web_sys::HtmlCanvasElement = doc.create_element("canvas").unwrap().dyn_into().unwrap();
    c.set_width(640);
    c.set_height(200);
    c
}

/// (column, row) of every pixel of exactly `rgb`.
fn pixels_of(c: &web_sys::HtmlCanvasElement, rgb: [u8; 3]) -> Vec<(usize, usize)> {
    let ctx: web_sys::CanvasRenderingContext2d =
        c.get_context("2d").unwrap().unwrap().dyn_into().unwrap();
    let data = ctx
        .get_image_data(0, 0, c.width() as i32, c.height() as i32)
        .unwrap()
        .data();
    let w = c.width() as usize;
    data.chunks(4)
        .enumerate()
        .filter(|(_, p)| p[..3] == rgb && p[3] == 255)
        .map(|(i, _)| (i % w, i / w))
        .collect()
}

#[wasm_bindgen_test]
fn live_plot_draws_traces_over_a_cached_background() {
    fn layer(b: &MinMaxBuffer<3>) -> LiveLayer<'_, 3> {
        LiveLayer {
            name: "",
            style: LayerStyle::Solid,
            buffer: b,
        }
    }
    const RED: [u8; 3] = [214, 39, 40];
    const BLUE: [u8; 3] = [31, 119, 180];
    let c = canvas();
    let mut plot = LivePlot::<3>::new("Accelerometer", "m/s^2", ["x", "y", "z"], 10.0);
    let mut raw = MinMaxBuffer::<3>::new(10.0, 600);

    // Empty: axes and "waiting for data", no trace colour.
    plot.draw(&c, &[layer(&raw)]).unwrap();
    assert!(inked(&c.clone().dyn_into().unwrap()) > 500);
    assert!(pixels_of(&c, RED).is_empty());
    // 5 s at 1 kHz drawn as 300 frames of 17 samples: x = 9.81, z = -2 m/s^2 constant.
    let mut t = 0.0;
    for _ in 0..300 {
        for _ in 0..17 {
            raw.push(t, [9.81, 0.5 * t.sin(), -2.0]);
            t += 1e-3;
        }
        plot.draw(&c, &[layer(&raw)]).unwrap();
    }
    // The background was drawn for "waiting" and for the first data, not per frame.
    assert_eq!(plot.background_redraws(), 2);
    let area = plot.area().unwrap();
    for (rgb, v) in [(RED, 9.81), (BLUE, -2.0)] {
        let px = pixels_of(&c, rgb);
        // Half the 10 s window is filled: about 290 columns, 2 px thick (plus the legend's sample line).
        assert!(px.len() > 500, "{} pixels of {rgb:?}", px.len());
        let trace: Vec<_> = px
            .iter()
            .filter(|p| p.0 as f64 > area.rect().0 + 200.0)
            .collect();
        let mean_row = trace.iter().map(|p| p.1 as f64).sum::<f64>() / trace.len() as f64;
        let want = area.map(-1.0, v).1;
        assert!(
            (mean_row - want).abs() < 1.5,
            "{rgb:?}: row {mean_row}, expected {want}"
        );
        // The newest samples are at the right edge (0 s), the oldest 5.1 s before.
        let right = trace.iter().map(|p| p.0).max().unwrap() as f64;
        let left = px
            .iter()
            .filter(|p| (p.1 as f64 - want).abs() < 3.0)
            .map(|p| p.0)
            .min()
            .unwrap() as f64;
        assert!(
            (right - area.map(0.0, v).0).abs() <= 2.0,
            "right end {right}"
        );
        assert!((left - area.map(-t, v).0).abs() <= 3.0, "left end {left}");
    }
    // A spike grows the y range at once (one new background), and the trace stays inside the plot.
    raw.push(t, [40.0, 0.0, -2.0]);
    plot.draw(&c, &[layer(&raw)]).unwrap();
    assert_eq!(plot.background_redraws(), 3);
    assert!(plot.area().unwrap().y.1 >= 40.0);
    // Calibrated over raw: the faint raw colour shows beside the solid calibrated one.
    let mut cal = MinMaxBuffer::<3>::new(10.0, 600);
    for k in 0..2000 {
        cal.push(k as f64 * 1e-3, [5.0, 0.0, 1.0]);
    }
    plot.draw(
        &c,
        &[
            LiveLayer {
                name: "raw",
                style: LayerStyle::Faint,
                buffer: &raw,
            },
            LiveLayer {
                name: "calibrated",
                style: LayerStyle::Solid,
                buffer: &cal,
            },
        ],
    )
    .unwrap();
    let pale_red = [
        ((214u16 + 510) / 3) as u8,
        ((39u16 + 510) / 3) as u8,
        ((40u16 + 510) / 3) as u8,
    ];
    assert!(pixels_of(&c, pale_red).len() > 200);
    assert!(pixels_of(&c, RED).len() > 200);
}

fn test_calibration(name: &str) -> CalibrationSet {
    let model =
        SensorModel::try_new(Matrix3::identity() * 1.1, Vector3::new(10.0, -5.0, 3.0)).unwrap();
    let meta = CalibrationMeta {
        method: "improved: ellipsoid fit".into(),
        samples: 1000,
        passes: 2,
        ..Default::default()
    };
    CalibrationSet {
        name: name.into(),
        board: "test board".into(),
        magnetometer: Some(SensorCalibration::new(
            SensorKind::Magnetometer,
            model,
            meta,
        )),
        ..Default::default()
    }
}

#[wasm_bindgen_test]
async fn library_lists_selects_and_deletes() {
    open_library().unwrap().reset().unwrap();
    let (root, state) = mount(|| view! { <LibraryScreen /> });
    sleep(30).await;
    assert!(
        root.query_selector(".empty").unwrap().is_some(),
        "an empty library says so"
    );
    let id = open_library()
        .unwrap()
        .save(&test_calibration("bench board"))
        .unwrap();
    state.library_version.update(|v| *v += 1);
    sleep(30).await;
    let row = find(&root, ".library-row");
    assert_eq!(
        row.get_attribute("data-name").as_deref(),
        Some("bench board")
    );
    assert!(row.text_content().unwrap().contains("test board"));
    // Selecting makes it the active calibration of the app.
    find(&root, ".library-row input[type=radio]").click();
    sleep(30).await;
    assert_eq!(
        state.active_id.get_untracked().as_deref(),
        Some(id.as_str())
    );
    assert_eq!(
        state.active.get_untracked().map(|c| c.name),
        Some("bench board".to_string())
    );
    // Rename.
    find(&root, ".library-row .actions button").click();
    sleep(30).await;
    let input: web_sys::HtmlInputElement = find(&root, "input.rename").dyn_into().unwrap();
    input.set_value("renamed board");
    input
        .dispatch_event(&web_sys::Event::new("input").unwrap())
        .unwrap();
    find(&root, ".library-row td.name button").click();
    sleep(30).await;
    assert_eq!(
        find(&root, ".library-row")
            .get_attribute("data-name")
            .as_deref(),
        Some("renamed board")
    );
    // Delete empties the list and clears the active calibration.
    find(&root, ".library-row button.danger").click();
    sleep(30).await;
    assert!(root.query_selector(".library-row").unwrap().is_none());
    assert!(state.active.get_untracked().is_none());
    // Undo brings it back under its id, applied again.
    find(&root, "#library-undo").click();
    sleep(30).await;
    assert_eq!(
        find(&root, ".library-row")
            .get_attribute("data-id")
            .as_deref(),
        Some(id.as_str())
    );
    assert_eq!(
        state.active.get_untracked().map(|c| c.name),
        Some("renamed board".to_string())
    );
    assert!(root.query_selector("#library-undo").unwrap().is_none());
}

#[wasm_bindgen_test]
async fn calibrate_steps_and_pose_ticks() {
    let (root, state) = mount(|| view! { <CalibrateScreen /> });
    sleep(30).await;
    assert!(root.query_selector("#step-body-mag").unwrap().is_some());
    find(&root, "#step-gyr").click();
    sleep(30).await;
    assert!(root.query_selector("#step-body-gyr").unwrap().is_some());
    assert!(root.query_selector("#step-body-mag").unwrap().is_none());
    // Three still poses (z up, x up, y up, 3 s each) joined by 1 s moves: three ticks.
    let mut rec = Recording::default();
    let poses = [
        Vector3::new(0.0, 0.0, 9.81),
        Vector3::new(9.81, 0.0, 0.0),
        Vector3::new(0.0, 9.81, 0.0),
    ];
    let fs = 100.0;
    let mut t = 0.0;
    for (k, p) in poses.iter().enumerate() {
        for i in 0..300 {
            let noise = 0.01 * ((i * 7 + k * 13) as f64).sin();
            rec.push(sample(t, p + Vector3::repeat(noise))).unwrap();
            t += 1.0 / fs;
        }
        if k + 1 < poses.len() {
            let q = UnitQuaternion::rotation_between(p, &poses[k + 1]).unwrap();
            for i in 0..100 {
                let f = i as f64 / 100.0;
                let a = UnitQuaternion::identity().slerp(&q, f) * p
                    + Vector3::new(2.0 * (f * 20.0).sin(), 0.0, 0.0);
                rec.push(sample(t, a)).unwrap();
                t += 1.0 / fs;
            }
        }
    }
    state.set_recording(rec, None, String::new());
    find(&root, "#step-acc").click();
    sleep(50).await;
    state.touch();
    sleep(700).await;
    state.touch();
    sleep(100).await;
    let count = text(&root, "#acc-pose-count");
    assert!(count.starts_with("3 distinct still poses"), "{count}");
    // The advice of the core's pose plan (the function the solvers refuse with): norm-only needs 9, and with a
    // gyrometer result in use gyro-aided would need 6.
    assert!(
        count.contains("thesis method (norm-only PSO): norm-only needs 9 (6 more)")
            && count.contains("with a gyrometer result in use, gyro-aided needs 6 (3 more)"),
        "{count}"
    );
    // Save with nothing solved says what to do instead of saving.
    find(&root, "#step-save").click();
    sleep(30).await;
    find(&root, "#save-calibration").click();
    sleep(30).await;
    assert!(text(&root, "#calibrate-error").contains("nothing to save yet"));
}

#[wasm_bindgen_test]
async fn position_integrates_the_recording() {
    let (root, state) = mount(|| view! { <PositionScreen /> });
    sleep(30).await;
    // Empty recording: the reason is shown.
    find(&root, "#position-compute").click();
    sleep(30).await;
    assert!(root
        .text_content()
        .unwrap()
        .contains("the recording is empty"));
    // 1.5 s still (the screen levels on the first second), 2 s at 0.5 m/s^2 along x (1 m, reaching 1 m/s),
    // then 1.495 s coasting at 1 m/s: 2.495 m.
    let mut rec = Recording::default();
    for i in 0..1000 {
        let t = i as f64 / 200.0;
        let a = if (1.5..3.5).contains(&t) { 0.5 } else { 0.0 };
        rec.push(sample(t, Vector3::new(a, 0.0, 9.80665))).unwrap();
    }
    state.set_recording(rec, None, String::new());
    let method: web_sys::HtmlSelectElement = find(&root, "#position-method").dyn_into().unwrap();
    method.set_value("plain");
    method
        .dispatch_event(&web_sys::Event::new("change").unwrap())
        .unwrap();
    sleep(30).await;
    find(&root, "#position-compute").click();
    sleep(60).await;
    let summary = text(&root, "#position-summary");
    let d: f64 = summary
        .split("distance travelled")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no distance in {summary}"));
    assert!(
        (d - 2.495).abs() < 0.01,
        "distance {d} m, expected 2.495 m: {summary}"
    );
    assert!(inked(&find(&root, "#position-path")) > 300);
}

/// Issue 12 items 3-4: the Calibrate step and results belong to the app state: leaving the screen and
/// coming back keeps them; a failed result shows its reason and offers no "Use this result".
#[wasm_bindgen_test]
async fn calibrate_state_survives_leaving_the_screen_and_failed_results_say_why() {
    use imu_lab_web::screens::calibrate_jobs::Outcome;
    use imu_lab_web::screens::calibrate_state::CalibrateState;
    use imu_lab_web::screens::calibrate_state::{Slot, Solved};
    use std::sync::Arc;
    let shown = RwSignal::new(true);
    let cs = CalibrateState::new();
    let (root, _state) = mount(move || {
        provide_context(cs);
        view! { {move || shown.get().then(|| view! { <CalibrateScreen /> })} }
    });
    sleep(30).await;
    find(&root, "#step-acc").click();
    sleep(30).await;
    let solved = |t: Matrix3<f64>, failure: Option<&str>| {
        Slot::Solved(Arc::new(Solved {
            outcome: Outcome {
                calibration: SensorCalibration::new(
                    SensorKind::Accelerometer,
                    SensorModel::try_new(t, Vector3::new(0.01, 0.02, 0.03)).unwrap(),
                    CalibrationMeta::default(),
                ),
                passes: 7,
                mag_quality: None,
                chain: None,
                set: None,
            },
            failure: failure.map(str::to_string),
            recording: Arc::new(Recording::default()),
            recording_id: 0,
            board: String::new(),
            seconds: 0.3,
        }))
    };
    cs.slots[2][1].set(solved(Matrix3::identity() * 1.01, None));
    cs.slots[2][0].set(solved(
        Matrix3::identity(),
        Some("bias_a,y = -2.000 m/s^2 sits on the particle swarm's +-2 bound"),
    ));
    sleep(30).await;
    // Another tab: the screen is gone.
    shown.set(false);
    sleep(30).await;
    assert!(root.query_selector("#step-body-acc").unwrap().is_none());
    assert!(!cs.shown.get_untracked());
    // Back: the same step and both boxes.
    shown.set(true);
    sleep(50).await;
    assert!(root.query_selector("#step-body-acc").unwrap().is_some());
    let improved = text(&root, ".result[data-method=improved]");
    assert!(
        improved.contains("Use this result") && improved.contains("solved in 0.3"),
        "{improved}"
    );
    let thesis = find(&root, ".result[data-method=thesis]");
    assert!(
        thesis.class_name().contains("failed"),
        "{}",
        thesis.class_name()
    );
    assert!(text(&root, ".result[data-method=thesis] .failed-reason")
        .contains("sits on the particle swarm"));
    assert!(thesis
        .query_selector("button.use-result")
        .unwrap()
        .is_none());
}
