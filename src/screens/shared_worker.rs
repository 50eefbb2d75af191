//! The worker a screen keeps: spawned on the first job, then reused for the page's life.

use leptos::prelude::*;

use crate::worker::WorkerClient;

/// The worker held in `store`, spawned (and stored) on first use; the error is a sentence for the page.
pub fn worker(
    store: StoredValue<Option<WorkerClient>, LocalStorage>,
) -> Result<WorkerClient, String> {
    if let Some(c) = store.get_value() {
        return Ok(c);
    }
    let c = WorkerClient::spawn().map_err(|e| e.to_string())?;
    store.set_value(Some(c.clone()));
    Ok(c)
}
