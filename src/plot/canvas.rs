//! The `<canvas>` a plot draws on, with its "PNG" export button; and the 3D-scatter canvas that turns
//! its view when dragged.

use leptos::html::Canvas;
use leptos::prelude::*;

use super::png::export_png;
use super::resize::{follow, next_key, unfollow};
use super::scatter3d::View3d;

/// Keeps the canvas in `node_ref` at its displayed size times devicePixelRatio while the calling component
/// lives (`super::resize`).
fn follow_size(node_ref: NodeRef<Canvas>) {
    let key = next_key();
    node_ref.on_load(move |c| follow(&c, key));
    on_cleanup(move || unfollow(key));
}

/// The PNG button's accessible name, after the plot's id ("position-path" -> "Save the position path plot
/// as PNG"), so that a screen reader tells the buttons apart.
pub fn png_button_name(id: &str) -> String {
    format!("Save the {} plot as PNG", id.replace(['-', '_'], " "))
}

/// A plot canvas `height` CSS px tall and as wide as its column, with a PNG button. Its backing store
/// follows its displayed size times devicePixelRatio (`super::resize`; `width` x `height` until it is
/// first measured). The caller draws into `node_ref` from an effect (drawing tracks the canvas's size, so
/// the effect re-runs when it changes). `id` names the canvas in the page (the end-to-end test reads its
/// pixels) and the exported file (`<id>.png`).
#[component]
pub fn PlotCanvas(
    #[prop(into)] id: String,
    node_ref: NodeRef<Canvas>,
    #[prop(default = 640)] width: u32,
    #[prop(default = 200)] height: u32,
) -> impl IntoView {
    follow_size(node_ref);
    // The displayed size never comes from the backing store (a canvas without a CSS width is as wide as its
    // backing store in CSS px: sizing that to the display times the ratio would widen it again).
    let style = format!("display: block; width: 100%; height: {height}px");
    let (error, set_error) = signal(None::<String>);
    let file_name = format!("{id}.png");
    let button_name = png_button_name(&id);
    let export = move |_| {
        if let Some(c) = node_ref.get_untracked() {
            set_error.set(export_png(&c, &file_name).err().map(|e| e.to_string()));
        }
    };
    view! {
        <figure class="plot">
            <canvas id=id node_ref=node_ref width=width height=height style=style role="img"></canvas>
            <figcaption>
                <button class="small" title="Save this plot as a PNG image" aria-label=button_name on:click=export>"PNG"</button>
                {move || error.get().map(|e| view! { <span class="error">{e}</span> })}
            </figcaption>
        </figure>
    }
}

/// A square 3D scatter canvas as wide as its column (`size` x `size` backing pixels until it is first
/// measured, then its displayed size times devicePixelRatio): dragging with the mouse or a finger, or the
/// arrow keys once it has the focus, turn `view` (the caller redraws when it changes). Its `aria-label` is
/// set by `draw_scatter`.
#[component]
pub fn ScatterCanvas(
    #[prop(into)] id: String,
    node_ref: NodeRef<Canvas>,
    view: RwSignal<View3d>,
    #[prop(default = 420)] size: u32,
) -> impl IntoView {
    follow_size(node_ref);
    let last = StoredValue::new(None::<(f64, f64)>);
    let down = move |ev: web_sys::PointerEvent| {
        last.set_value(Some((ev.client_x(), ev.client_y())));
        if let Some(c) = node_ref.get_untracked() {
            let _ = c.set_pointer_capture(ev.pointer_id());
        }
    };
    let moved = move |ev: web_sys::PointerEvent| {
        if let Some((x, y)) = last.get_value() {
            let (nx, ny) = (ev.client_x(), ev.client_y());
            view.update(|v| v.drag(nx - x, ny - y));
            last.set_value(Some((nx, ny)));
        }
    };
    let up = move |_: web_sys::PointerEvent| last.set_value(None);
    let key = move |ev: web_sys::KeyboardEvent| {
        let mut turned = false;
        view.update(|v| turned = v.key(&ev.key()));
        if turned {
            ev.prevent_default();
        }
    };
    let (error, set_error) = signal(None::<String>);
    let file_name = format!("{id}.png");
    let button_name = png_button_name(&id);
    let export = move |_| {
        if let Some(c) = node_ref.get_untracked() {
            set_error.set(export_png(&c, &file_name).err().map(|e| e.to_string()));
        }
    };
    view! {
        <figure class="plot scatter">
            <canvas
                id=id
                node_ref=node_ref
                width=size
                height=size
                style="display: block; width: 100%; aspect-ratio: 1 / 1; height: auto; touch-action: none; cursor: grab"
                tabindex="0"
                role="img"
                aria-roledescription="3-D scatter, turn with the arrow keys"
                on:keydown=key
                on:pointerdown=down
                on:pointermove=moved
                on:pointerup=up
                on:pointercancel=up
            ></canvas>
            <figcaption>
                <button class="small" title="Save this plot as a PNG image" aria-label=button_name on:click=export>"PNG"</button>
                {move || error.get().map(|e| view! { <span class="error">{e}</span> })}
            </figcaption>
        </figure>
    }
}
