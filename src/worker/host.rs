//! The worker's event loop glue (wasm only): listens on `self.onmessage`, hands each request to
//! [`handle_request`] (JSON text) or [`handle_packed_request`] (`{ json, columns }`, a big recording packed
//! in a transferred `Float64Array`), posts every [`Response`] back as JSON text (a big track's arrays
//! packed beside it, `super::packed`), and announces `Ready` once listening.

use super::protocol::Response;
use super::server::{handle_packed_request, handle_request};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

fn post(scope: &web_sys::DedicatedWorkerGlobalScope, r: Response) {
    let mut r = r;
    // A big track goes back as a transferred Float64Array beside the JSON (`super::packed`).
    let columns = match &mut r {
        Response::Done { result, .. } => result.take_packed(),
        _ => None,
    };
    // Serializing our own enum cannot fail (no maps with non-string keys); if it ever did, report it as text.
    let text = serde_json::to_string(&r).unwrap_or_else(|e| {
        format!(
            r#"{{"type":"failed","id":{},"message":"the worker could not encode its answer: {e}"}}"#,
            r.id().unwrap_or(0)
        )
    });
    // post_message only fails for uncloneable values; strings and transferred arrays always go.
    match columns {
        Some(c) => {
            let (message, transfer) = super::packed::to_message(&text, &c);
            let _ = scope.post_message_with_transfer(&message, &transfer);
        }
        None => {
            let _ = scope.post_message(&JsValue::from_str(&text));
        }
    }
}

/// Starts serving requests in this dedicated worker. Does nothing outside a dedicated worker.
pub fn serve() {
    let Ok(scope) = js_sys::global().dyn_into::<web_sys::DedicatedWorkerGlobalScope>() else {
        web_sys::console::error_1(&"imu-lab worker: not running in a dedicated worker".into());
        return;
    };
    let reply_scope = scope.clone();
    let on_message =
        Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |ev: web_sys::MessageEvent| {
            let data = ev.data();
            let mut reply = |r| post(&reply_scope, r);
            if let Some(text) = data.as_string() {
                handle_request(&text, &mut reply);
                return;
            }
            // `{ json, columns }`: the request and its recording packed in a Float64Array.
            match super::packed::from_message(&data) {
                Some((text, columns)) => handle_packed_request(&text, &columns, &mut reply),
                // Not a request: answered as unreadable (a sentence saying to reload).
                None => handle_request("", &mut reply),
            }
        });
    scope.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    // The handler lives as long as the worker.
    on_message.forget();
    post(&scope, Response::Ready);
}
