//! Component tests of the plot canvases (wasm-bindgen-test in headless Chromium): a plot's backing store
//! follows its displayed size times devicePixelRatio, the effect that drew it re-runs when (and only when)
//! that size changes, and the canvas is no longer followed once its component is gone (issue 18 item 9).
//!
//! Run: `CHROMEDRIVER=/usr/bin/chromedriver cargo test --target wasm32-unknown-unknown --test web_ui_plots`.
#![cfg(target_arch = "wasm32")]

mod common;

use std::cell::Cell;
use std::rc::Rc;

use common::sleep;
use imu_lab_web::plot::plot_size::TICK_FONT_CSS_PX;
use imu_lab_web::plot::{decimate, draw_series, Layer, LayerStyle, PlotCanvas, SeriesSpec};
use leptos::html::Canvas;
use leptos::prelude::*;
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

fn canvas_in(root: &web_sys::HtmlElement) -> web_sys::HtmlCanvasElement {
    root.query_selector("canvas")
        .unwrap()
        .expect("no canvas")
        .dyn_into()
        .unwrap()
}

/// A 500-px wide div in the page holding one plot (shown while the returned signal says so) that draws `f`
/// over 2 s with `title`, the count of its draws, and the mount (kept alive by `std::mem::forget`).
fn mount_plot(
    doc: &web_sys::Document,
    title: &'static str,
    f: fn(f64) -> f64,
    id: &'static str,
    height: u32,
) -> (
    web_sys::HtmlElement,
    Rc<Cell<u32>>,
    WriteSignal<bool>,
    impl Sized,
) {
    let div: web_sys::HtmlElement = doc.create_element("div").unwrap().dyn_into().unwrap();
    div.style().set_property("width", "500px").unwrap();
    doc.body().unwrap().append_child(&div).unwrap();
    let draws = Rc::new(Cell::new(0u32));
    let (show, set_show) = signal(true);
    let counted = draws.clone();
    let handle = leptos::mount::mount_to(div.clone(), move || {
        let node = NodeRef::<Canvas>::new();
        let counted = counted.clone();
        Effect::new(move |_| {
            let Some(c) = node.get() else { return };
            counted.set(counted.get() + 1);
            let t: Vec<f64> = (0..200).map(|k| k as f64 * 0.01).collect();
            let v: Vec<[f64; 1]> = t.iter().map(|&t| [f(t)]).collect();
            let b = decimate(&t, &v, 600);
            let spec = SeriesSpec {
                title,
                unit: "m",
                channels: ["x"],
                x_range: None,
            };
            let layer = Layer {
                name: "",
                style: LayerStyle::Solid,
                buckets: &b,
            };
            draw_series(&c, &spec, &[layer]).unwrap();
        });
        view! {
            <Show when=move || show.get()>
                <PlotCanvas id=id node_ref=node height=height />
            </Show>
        }
    });
    (div, draws, set_show, handle)
}

#[wasm_bindgen_test]
async fn a_plot_follows_its_displayed_size_and_redraws_once_per_change() {
    let doc = web_sys::window().unwrap().document().unwrap();
    let dpr = web_sys::window().unwrap().device_pixel_ratio();
    let (div, draws, set_show, handle) = mount_plot(&doc, "Test", f64::sin, "test-plot", 180);
    sleep(200).await;
    let c = canvas_in(&div);
    let css = |c: &web_sys::HtmlCanvasElement| {
        let r = c.get_bounding_client_rect();
        (r.width(), r.height())
    };
    // The canvas fills its figure (the 500 px div less the figure's default 40 px side margins; no page
    // stylesheet here) at its 180 CSS px height; the backing store is that times the ratio.
    let (css_w, css_h) = css(&c);
    assert!(
        (css_w - 420.0).abs() < 0.5 && (css_h - 180.0).abs() < 0.5,
        "{css_w} x {css_h}"
    );
    assert!(
        (f64::from(c.width()) - 420.0 * dpr).abs() <= 1.0,
        "width {}",
        c.width()
    );
    assert!(
        (f64::from(c.height()) - 180.0 * dpr).abs() <= 1.0,
        "height {}",
        c.height()
    );
    assert_eq!(
        c.get_attribute("data-font-px")
            .unwrap()
            .parse::<f64>()
            .unwrap(),
        TICK_FONT_CSS_PX * dpr
    );
    // Drawn at the first (default) size and once more at the measured size, then left alone: no loop.
    let settled = draws.get();
    assert!((1..=2).contains(&settled), "{settled} draws");
    sleep(300).await;
    assert_eq!(
        draws.get(),
        settled,
        "the plot redraws without a size change"
    );

    // Narrower: the backing store follows and the plot is redrawn once.
    div.style().set_property("width", "320px").unwrap();
    sleep(200).await;
    assert!((css(&c).0 - 240.0).abs() < 0.5, "{:?}", css(&c));
    assert!(
        (f64::from(c.width()) - 240.0 * dpr).abs() <= 1.0,
        "width {}",
        c.width()
    );
    assert_eq!(draws.get(), settled + 1);
    let inked = {
        let ctx: web_sys::CanvasRenderingContext2d =
            c.get_context("2d").unwrap().unwrap().dyn_into().unwrap();
        let d = ctx
            .get_image_data(0, 0, c.width() as i32, c.height() as i32)
            .unwrap()
            .data();
        d.chunks(4).filter(|p| p[0] < 200).count()
    };
    assert!(
        inked > 500,
        "the resized plot is blank ({inked} dark pixels)"
    );
    // Same width again (a layout pass that changes nothing): no redraw.
    div.style().set_property("width", "320.2px").unwrap();
    sleep(200).await;
    assert_eq!(draws.get(), settled + 1);

    // Gone: its component unfollows it; a resize of the page afterwards draws nothing.
    set_show.set(false);
    sleep(100).await;
    assert!(div.query_selector("canvas").unwrap().is_none());
    div.style().set_property("width", "400px").unwrap();
    sleep(200).await;
    assert_eq!(draws.get(), settled + 1);
    assert_eq!(c.width(), (240.0 * dpr).round() as u32);
    std::mem::forget(handle);
}

/// Installs a fake `window.matchMedia` (each query an `EventTarget` kept in `window.__ratioQueries`, its
/// text in `.query`) and makes `devicePixelRatio` settable (`window.__setRatio(r)`); `__restoreRatio()` undoes
/// both. A real ratio change cannot be made from inside the page; the fake fires the same `change` event.
fn fake_ratio() {
    js_sys::Function::new_no_args(
        "const realMatch = window.matchMedia;
         window.__ratioQueries = [];
         window.matchMedia = (q) => { const t = new EventTarget(); t.query = q; window.__ratioQueries.push(t); return t; };
         window.__setRatio = (r) => Object.defineProperty(window, 'devicePixelRatio', { get: () => r, configurable: true });
         window.__restoreRatio = () => { delete window.devicePixelRatio; window.matchMedia = realMatch; };",
    )
    .call0(&wasm_bindgen::JsValue::NULL)
    .unwrap();
}

fn js(code: &str) -> wasm_bindgen::JsValue {
    js_sys::Function::new_no_args(code)
        .call0(&wasm_bindgen::JsValue::NULL)
        .unwrap()
}

/// The queries armed so far (their texts, oldest first).
fn ratio_queries() -> Vec<String> {
    let v = js("return window.__ratioQueries.map((t) => t.query);");
    js_sys::Array::from(&v)
        .iter()
        .map(|q| q.as_string().unwrap())
        .collect()
}

#[wasm_bindgen_test]
async fn a_plot_follows_a_device_pixel_ratio_change_at_the_same_size() {
    use imu_lab_web::plot::resize::{ratio_query, ratio_watch};
    let doc = web_sys::window().unwrap().document().unwrap();
    let dpr = web_sys::window().unwrap().device_pixel_ratio();
    fake_ratio();
    let (div, draws, set_show, handle) = mount_plot(&doc, "Ratio", f64::cos, "ratio-plot", 150);
    sleep(200).await;
    let c = canvas_in(&div);
    let backing = |c: &web_sys::HtmlCanvasElement| (c.width(), c.height());
    let at = |r: f64| ((420.0 * r).round() as u32, (150.0 * r).round() as u32);
    assert_eq!(backing(&c), at(dpr));
    // Armed for the page's ratio when the plot was followed.
    assert_eq!(ratio_queries(), vec![ratio_query(dpr)]);
    assert_eq!(ratio_watch(), Some(dpr));
    let settled = draws.get();

    // The ratio doubles (another screen), the CSS size stays: the backing store and the font follow, one
    // redraw, and the watch is re-armed for the new ratio.
    let r2 = dpr * 2.0;
    js(&format!("window.__setRatio({r2});"));
    js("window.__ratioQueries[0].dispatchEvent(new Event('change'));");
    sleep(200).await;
    let r = c.get_bounding_client_rect();
    assert!((r.width() - 420.0).abs() < 0.5 && (r.height() - 150.0).abs() < 0.5);
    assert_eq!(backing(&c), at(r2));
    assert_eq!(c.get_attribute("data-plot-scale").unwrap(), format!("{r2}"));
    assert_eq!(
        c.get_attribute("data-font-px")
            .unwrap()
            .parse::<f64>()
            .unwrap(),
        TICK_FONT_CSS_PX * r2
    );
    assert_eq!(draws.get(), settled + 1);
    assert_eq!(ratio_queries(), vec![ratio_query(dpr), ratio_query(r2)]);
    assert_eq!(ratio_watch(), Some(r2));

    // The old query's listener was removed: its change does nothing; the new one's does (1.5 x).
    let r3 = dpr * 1.5;
    js(&format!("window.__setRatio({r3});"));
    js("window.__ratioQueries[0].dispatchEvent(new Event('change'));");
    sleep(200).await;
    assert_eq!(backing(&c), at(r2));
    assert_eq!(draws.get(), settled + 1);
    js("window.__ratioQueries[1].dispatchEvent(new Event('change'));");
    sleep(200).await;
    assert_eq!(backing(&c), at(r3));
    assert_eq!(draws.get(), settled + 2);
    assert_eq!(ratio_watch(), Some(r3));

    // Gone: the watch is removed with the last followed canvas; a later change draws nothing.
    set_show.set(false);
    sleep(100).await;
    assert!(div.query_selector("canvas").unwrap().is_none());
    assert_eq!(ratio_watch(), None);
    js(&format!("window.__setRatio({r2});"));
    js("window.__ratioQueries[2].dispatchEvent(new Event('change'));");
    sleep(200).await;
    assert_eq!(draws.get(), settled + 2);
    assert_eq!(ratio_queries().len(), 3);
    js("window.__restoreRatio();");
    std::mem::forget(handle);
}
