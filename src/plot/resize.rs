//! Keeps every plot canvas's backing store at its displayed size times `window.devicePixelRatio`
//! (`super::plot_size`), and redraws the plots when it changes.
//!
//! One `ResizeObserver` follows every plot canvas on the page ([`follow`] when the canvas is mounted,
//! [`unfollow`] when its component goes away). Its callback runs after layout, with each canvas's content
//! box already measured, so nothing forces a layout: not at a resize, and not on the Live screen's frames,
//! which read the cached scale from the canvas ([`size_of`]: its `width`, `height` and `data-plot-scale`).
//! Only a canvas whose backing store would change is touched; then a trigger that every drawing function
//! tracks ([`size_of`] reads it) re-runs the effects that drew plots, before the browser paints. The
//! canvases' CSS sizes do not depend on their backing stores (width 100 %, a fixed CSS height or aspect
//! ratio), so a redraw never resizes a canvas again: no loop.
//!
//! A change of `devicePixelRatio` alone (the window moved to another screen, some browser zooms) resizes no
//! content box, so the observer says nothing: a `matchMedia("(resolution: Xdppx)")` query for the current
//! ratio does ([`arm_ratio_watch`]). When it stops matching, every followed canvas is observed again, which
//! delivers its content box to the same callback (a new observation always reports the current size), now
//! with the new ratio; then the query is re-armed for that ratio. It is armed while some canvas is followed
//! and removed when the last one's component goes away.

use std::cell::RefCell;

use leptos::prelude::{ArcTrigger, Notify, Track};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{EventTarget, HtmlCanvasElement, ResizeObserver, ResizeObserverEntry};

use super::plot_size::{plot_size, PlotSize};

/// The scale a canvas was last sized for (device px per CSS px), read by [`size_of`].
pub const SCALE_ATTR: &str = "data-plot-scale";

/// The ratio query's `change` listener.
type RatioListener = Closure<dyn FnMut(web_sys::Event)>;

thread_local! {
    static RESIZED: ArcTrigger = ArcTrigger::new();
    static OBSERVER: RefCell<Option<ResizeObserver>> = const { RefCell::new(None) };
    static FOLLOWED: RefCell<Vec<(u64, HtmlCanvasElement)>> = const { RefCell::new(Vec::new()) };
    static NEXT_KEY: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
    /// The armed `matchMedia` query (a `MediaQueryList`, as an `EventTarget`) and the ratio it is for.
    static RATIO_QUERY: RefCell<Option<(EventTarget, f64)>> = const { RefCell::new(None) };
    /// The query's `change` listener (one for the page's lifetime).
    static RATIO_LISTENER: RefCell<Option<RatioListener>> = const { RefCell::new(None) };
}

/// The size `canvas` is drawn at: its backing store and the scale it was sized for (1 if it never was).
/// Called from an effect, it makes the effect re-run when any plot canvas is resized.
pub fn size_of(canvas: &HtmlCanvasElement) -> PlotSize {
    RESIZED.with(|t| t.track());
    let scale = canvas
        .get_attribute(SCALE_ATTR)
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(1.0);
    PlotSize::of_backing(canvas.width(), canvas.height(), scale)
}

/// Records on `canvas` the tick-label font it was drawn with: `data-font-px` in device px and
/// `data-font-css-px` in CSS px (what a reader sees; the end-to-end test checks it is >= 10).
pub fn mark_font(canvas: &HtmlCanvasElement, size: &PlotSize, font_css_px: f64) {
    let _ = canvas.set_attribute("data-font-px", &format!("{}", size.px(font_css_px)));
    let _ = canvas.set_attribute("data-font-css-px", &format!("{font_css_px}"));
}

/// Applies a measured content box (CSS px) to `canvas`; whether its backing store changed.
fn apply(canvas: &HtmlCanvasElement, css_w: f64, css_h: f64, dpr: f64) -> bool {
    let Some(s) = plot_size(css_w, css_h, dpr) else {
        return false;
    };
    let scale = format!("{}", s.scale);
    if canvas.width() == s.width
        && canvas.height() == s.height
        && canvas.get_attribute(SCALE_ATTR).as_deref() == Some(scale.as_str())
    {
        return false;
    }
    // Setting the size clears the canvas; the effects that drew it redraw it at once (RESIZED).
    canvas.set_width(s.width);
    canvas.set_height(s.height);
    let _ = canvas.set_attribute(SCALE_ATTR, &scale);
    true
}

fn on_resize(entries: js_sys::Array) {
    let dpr = web_sys::window().map_or(1.0, |w| w.device_pixel_ratio());
    let mut changed = false;
    for entry in entries.iter() {
        let Ok(entry) = entry.dyn_into::<ResizeObserverEntry>() else {
            continue;
        };
        let Ok(canvas) = entry.target().dyn_into::<HtmlCanvasElement>() else {
            continue;
        };
        let r = entry.content_rect();
        changed |= apply(&canvas, r.width(), r.height(), dpr);
    }
    if changed {
        RESIZED.with(|t| t.notify());
    }
}

fn with_observer(f: impl FnOnce(&ResizeObserver)) {
    OBSERVER.with(|o| {
        let mut o = o.borrow_mut();
        if o.is_none() {
            // One callback for the page's lifetime (the observer outlives every screen).
            let cb = Closure::<dyn FnMut(js_sys::Array)>::new(on_resize);
            *o = ResizeObserver::new(cb.as_ref().unchecked_ref()).ok();
            cb.forget();
        }
        if let Some(o) = o.as_ref() {
            f(o);
        }
    });
}

/// The media query that matches while the device pixel ratio is `dpr`.
pub fn ratio_query(dpr: f64) -> String {
    format!("(resolution: {dpr}dppx)")
}

/// `window.matchMedia(query)` as an event target (web-sys's `MediaQueryList` binding is not built for this
/// page: `EventTarget` is all the watch needs).
fn match_media(query: &str) -> Option<EventTarget> {
    let window = web_sys::window()?;
    let f: js_sys::Function = js_sys::Reflect::get(&window, &"matchMedia".into())
        .ok()?
        .dyn_into()
        .ok()?;
    f.call1(&window, &query.into()).ok()?.dyn_into().ok()
}

fn with_ratio_listener(f: impl FnOnce(&js_sys::Function)) {
    RATIO_LISTENER.with(|l| {
        let mut l = l.borrow_mut();
        let cb = l.get_or_insert_with(|| RatioListener::new(|_: web_sys::Event| on_ratio_change()));
        f(cb.as_ref().unchecked_ref());
    });
}

/// Listens for the device pixel ratio leaving its current value (nothing if already armed for it).
fn arm_ratio_watch() {
    let dpr = web_sys::window().map_or(1.0, |w| w.device_pixel_ratio());
    if RATIO_QUERY.with(|q| q.borrow().as_ref().is_some_and(|(_, d)| *d == dpr)) {
        return;
    }
    disarm_ratio_watch();
    let Some(query) = match_media(&ratio_query(dpr)) else {
        return;
    };
    with_ratio_listener(|cb| {
        let _ = query.add_event_listener_with_callback("change", cb);
    });
    RATIO_QUERY.with(|q| *q.borrow_mut() = Some((query, dpr)));
}

/// Removes the ratio listener (no canvas left to keep).
fn disarm_ratio_watch() {
    if let Some((query, _)) = RATIO_QUERY.with(|q| q.borrow_mut().take()) {
        with_ratio_listener(|cb| {
            let _ = query.remove_event_listener_with_callback("change", cb);
        });
    }
}

/// The ratio changed: every followed canvas is observed anew (its size reaches `on_resize`, which reads the
/// new ratio and redraws the plots whose backing stores change), and the watch is re-armed for the new ratio.
fn on_ratio_change() {
    let canvases: Vec<HtmlCanvasElement> =
        FOLLOWED.with(|f| f.borrow().iter().map(|(_, c)| c.clone()).collect());
    with_observer(|o| {
        for c in &canvases {
            o.unobserve(c);
            o.observe(c);
        }
    });
    if canvases.is_empty() {
        disarm_ratio_watch();
    } else {
        arm_ratio_watch();
    }
}

/// Whether the ratio watch is armed, and for which ratio (component tests).
pub fn ratio_watch() -> Option<f64> {
    RATIO_QUERY.with(|q| q.borrow().as_ref().map(|(_, d)| *d))
}

/// A new key for [`follow`] and [`unfollow`] (a component takes one when it is created, so its cleanup
/// knows it before the canvas is mounted).
pub fn next_key() -> u64 {
    NEXT_KEY.with(|k| {
        k.set(k.get() + 1);
        k.get()
    })
}

/// Starts keeping `canvas` at its displayed size under `key` (its first size arrives before the next paint).
pub fn follow(canvas: &HtmlCanvasElement, key: u64) {
    with_observer(|o| o.observe(canvas));
    FOLLOWED.with(|f| f.borrow_mut().push((key, canvas.clone())));
    arm_ratio_watch();
}

/// Stops following the canvas followed under `key` (its component went away).
pub fn unfollow(key: u64) {
    let canvas = FOLLOWED.with(|f| {
        let mut f = f.borrow_mut();
        let i = f.iter().position(|(k, _)| *k == key)?;
        Some(f.swap_remove(i).1)
    });
    if let Some(c) = canvas {
        with_observer(|o| o.unobserve(&c));
    }
    if FOLLOWED.with(|f| f.borrow().is_empty()) {
        disarm_ratio_watch();
    }
}
