//! The workers the screens keep: spawned on the first job, then reused for the page's life.

use std::cell::RefCell;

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

thread_local! {
    /// The calibration workers, one per method (0 = thesis, 1 = improved), for the page's life.
    static METHOD_WORKERS: RefCell<[Option<WorkerClient>; 2]> = const { RefCell::new([None, None]) };
}

/// The calibration worker of method slot `i` (0 = thesis, 1 = improved), spawned on first use. One per
/// method, so that the 0.25 s improved fit never queues behind a minute of thesis EKF; they are the page's,
/// not a screen's, so a solve survives leaving the screen.
pub fn method_worker(i: usize) -> Result<WorkerClient, String> {
    if let Some(c) = METHOD_WORKERS.with(|w| w.borrow()[i.min(1)].clone()) {
        return Ok(c);
    }
    let c = WorkerClient::spawn().map_err(|e| e.to_string())?;
    METHOD_WORKERS.with(|w| w.borrow_mut()[i.min(1)] = Some(c.clone()));
    Ok(c)
}

/// The calibration worker of method slot `i` if it was spawned.
pub fn method_worker_if_spawned(i: usize) -> Option<WorkerClient> {
    METHOD_WORKERS.with(|w| w.borrow()[i.min(1)].clone())
}
