//! The 2D context of a plot canvas, created with `willReadFrequently`: the live plots read their
//! offscreen backgrounds back (`getImageData`) and every plot can be read back for its PNG export, which a
//! GPU-backed canvas makes slow (Chromium warns about "multiple readback operations"). The first
//! `getContext` call fixes a canvas's attributes, so every plot asks through here before drawing.

use wasm_bindgen::JsCast;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement};

/// The canvas's 2D context (created with `willReadFrequently: true` if this is the first request).
pub fn context_2d(canvas: &HtmlCanvasElement) -> Option<CanvasRenderingContext2d> {
    let opts = js_sys::Object::new();
    let _ = js_sys::Reflect::set(&opts, &"willReadFrequently".into(), &true.into());
    canvas
        .get_context_with_context_options("2d", &opts)
        .ok()
        .flatten()
        .and_then(|c| c.dyn_into().ok())
}
