//! The page side: [`WorkerClient`] spawns the worker, sends [`Job`]s, routes progress to a callback and resolves
//! each job's future with its result. Wasm only.
//!
//! Cancel terminates the worker and spawns a new one: a running job is one busy wasm call that cannot read
//! a "cancel" message until it returns, so terminating is the only prompt way to stop it.

use super::protocol::{Job, JobResult, Request, Response};
use futures_channel::oneshot;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::rc::{Rc, Weak};
use thiserror::Error;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// Where Trunk puts the worker's loader (`data-type="worker" data-loader-shim`, bin "worker").
pub const WORKER_URL: &str = "./worker_loader.js";

/// Why a job did not produce a result.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum WorkerError {
    #[error("the calculation worker could not start ({0}): reload the page; if this persists the site is missing worker_loader.js")]
    Spawn(String),
    #[error("the calculation worker stopped with an error ({0}): the job was lost; run it again")]
    Crashed(String),
    #[error("the job was cancelled")]
    Cancelled,
    #[error("{0}")]
    Failed(String),
    #[error(
        "the calculation worker sent a message the page does not understand ({0}): reload the page"
    )]
    Protocol(String),
}

type ProgressFn = Box<dyn FnMut(f64, &str)>;

/// Runs `f` and records its span as the performance measure `name` (visible in the browser's performance
/// panel; `e2e/post-bench.mjs` reads them). A few microseconds; nothing where there is no `window`.
pub fn measured<T>(name: &str, f: impl FnOnce() -> T) -> T {
    let perf = web_sys::window().and_then(|w| w.performance());
    let start = format!("{name}:start");
    if let Some(p) = &perf {
        let _ = p.mark(&start);
    }
    let out = f();
    if let Some(p) = &perf {
        let _ = p.measure_with_str(name, &start);
        // The timeline keeps entries until cleared: keep the measure only.
        p.clear_marks_with_mark_name(&start);
    }
    out
}

/// Messages shorter than this (progress, small results) are decoded without a performance measure, so
/// a long session does not pile up timeline entries, bytes of JSON.
const MEASURED_MESSAGE_BYTES: usize = 4096;

struct Pending {
    on_progress: Option<ProgressFn>,
    done: oneshot::Sender<Result<JobResult, WorkerError>>,
}

struct Inner {
    url: String,
    worker: Option<web_sys::Worker>,
    ready: bool,
    queue: Vec<Outgoing>,
    next_id: u64,
    pending: BTreeMap<u64, Pending>,
    spawned: u32,
    _on_message: Option<Closure<dyn FnMut(web_sys::MessageEvent)>>,
    _on_error: Option<Closure<dyn FnMut(web_sys::ErrorEvent)>>,
}

/// A request on its way to the worker.
enum Outgoing {
    /// The request as JSON text.
    Text(String),
    /// The request as JSON text without its recording, and the recording packed (`super::packed`).
    Packed { text: String, columns: Vec<f64> },
}

impl Outgoing {
    fn post(self, w: &web_sys::Worker) {
        // A failure to post means the worker is gone, which its onerror reports.
        match self {
            Outgoing::Text(text) => {
                let _ = w.post_message(&JsValue::from_str(&text));
            }
            Outgoing::Packed { text, columns } => {
                let (message, transfer) = super::packed::to_message(&text, &columns);
                let _ = w.post_message_with_transfer(&message, &transfer);
            }
        }
    }
}

/// A handle to the calculation worker. Cheap to clone (shared).
#[derive(Clone)]
pub struct WorkerClient {
    inner: Rc<RefCell<Inner>>,
}

impl WorkerClient {
    /// Spawns the worker at [`WORKER_URL`].
    pub fn spawn() -> Result<Self, WorkerError> {
        Self::spawn_at(WORKER_URL)
    }

    /// Spawns a classic worker from `url` (tests use a Blob URL of a JS fake).
    pub fn spawn_at(url: &str) -> Result<Self, WorkerError> {
        let client = WorkerClient {
            inner: Rc::new(RefCell::new(Inner {
                url: url.to_string(),
                worker: None,
                ready: false,
                queue: Vec::new(),
                next_id: 1,
                pending: BTreeMap::new(),
                spawned: 0,
                _on_message: None,
                _on_error: None,
            })),
        };
        client.start_worker()?;
        Ok(client)
    }

    fn start_worker(&self) -> Result<(), WorkerError> {
        let url = self.inner.borrow().url.clone();
        let opts = web_sys::WorkerOptions::new();
        opts.set_type(web_sys::WorkerType::Classic);
        opts.set_name("imu-lab-worker");
        let worker = web_sys::Worker::new_with_options(&url, &opts)
            .map_err(|e| WorkerError::Spawn(crate::storage::js_error_text(&e)))?;
        let weak = Rc::downgrade(&self.inner);
        let on_message = Closure::<dyn FnMut(web_sys::MessageEvent)>::new({
            let weak = weak.clone();
            move |ev: web_sys::MessageEvent| on_message(&weak, ev)
        });
        let on_error =
            Closure::<dyn FnMut(web_sys::ErrorEvent)>::new(move |ev: web_sys::ErrorEvent| {
                ev.prevent_default();
                let msg = ev.message();
                fail_all(
                    &weak,
                    WorkerError::Crashed(if msg.is_empty() {
                        "the worker script failed to load".into()
                    } else {
                        msg
                    }),
                );
            });
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        let mut inner = self.inner.borrow_mut();
        inner.worker = Some(worker);
        inner.ready = false;
        inner.spawned += 1;
        inner._on_message = Some(on_message);
        inner._on_error = Some(on_error);
        Ok(())
    }

    /// Runs `job` in the worker; `on_progress(fraction 0..=1, stage)` is called as it advances. Resolves with
    /// the result, the job's failure message (`WorkerError::Failed`), `Cancelled` or `Crashed`.
    pub async fn run(
        &self,
        job: Job,
        on_progress: impl FnMut(f64, &str) + 'static,
    ) -> Result<JobResult, WorkerError> {
        if self.inner.borrow().worker.is_none() {
            self.start_worker()?;
        }
        let (tx, rx) = oneshot::channel();
        measured("imu-lab:job-post", || {
            let mut job = job;
            // A big recording goes beside the JSON as a transferred Float64Array (`super::packed`).
            let columns = job.take_packed();
            let message = {
                let mut inner = self.inner.borrow_mut();
                let id = inner.next_id;
                inner.next_id += 1;
                let text = serde_json::to_string(&Request { id, job })
                    .map_err(|e| WorkerError::Protocol(e.to_string()))?;
                inner.pending.insert(
                    id,
                    Pending {
                        on_progress: Some(Box::new(on_progress)),
                        done: tx,
                    },
                );
                match columns {
                    Some(columns) => Outgoing::Packed { text, columns },
                    None => Outgoing::Text(text),
                }
            };
            self.send(message);
            Ok::<(), WorkerError>(())
        })?;
        rx.await.unwrap_or(Err(WorkerError::Cancelled))
    }

    fn send(&self, message: Outgoing) {
        let mut inner = self.inner.borrow_mut();
        match (&inner.worker, inner.ready) {
            (Some(w), true) => message.post(w),
            _ => inner.queue.push(message),
        }
    }

    /// Stops every running and queued job (they resolve with `Cancelled`) by terminating the worker, and spawns
    /// a fresh one for the next job.
    pub fn cancel(&self) -> Result<(), WorkerError> {
        let pending = {
            let mut inner = self.inner.borrow_mut();
            if let Some(w) = inner.worker.take() {
                w.terminate();
            }
            inner.queue.clear();
            inner.ready = false;
            std::mem::take(&mut inner.pending)
        };
        for (_, p) in pending {
            let _ = p.done.send(Err(WorkerError::Cancelled));
        }
        self.start_worker()
    }

    /// Jobs sent and not finished.
    pub fn pending(&self) -> usize {
        self.inner.borrow().pending.len()
    }

    /// How many workers this client has spawned (1 + one per cancel or crash recovery).
    pub fn spawned(&self) -> u32 {
        self.inner.borrow().spawned
    }

    /// Whether the current worker has announced `Ready`.
    pub fn is_ready(&self) -> bool {
        self.inner.borrow().ready
    }
}

impl Drop for Inner {
    fn drop(&mut self) {
        if let Some(w) = self.worker.take() {
            w.terminate();
        }
    }
}

fn fail_all(weak: &Weak<RefCell<Inner>>, err: WorkerError) {
    let Some(inner) = weak.upgrade() else { return };
    let pending = {
        let mut inner = inner.borrow_mut();
        if let Some(w) = inner.worker.take() {
            w.terminate();
        }
        inner.ready = false;
        inner.queue.clear();
        std::mem::take(&mut inner.pending)
    };
    for (_, p) in pending {
        let _ = p.done.send(Err(err.clone()));
    }
}

fn on_message(weak: &Weak<RefCell<Inner>>, ev: web_sys::MessageEvent) {
    let Some(inner) = weak.upgrade() else { return };
    let data = ev.data();
    // JSON text, or `{ json, columns }` for a big track (`super::packed`).
    let Some((text, columns)) = data
        .as_string()
        .map(|t| (t, None))
        .or_else(|| super::packed::from_message(&data).map(|(t, c)| (t, Some(c))))
    else {
        fail_all(
            weak,
            WorkerError::Protocol("a message that is neither text nor a packed result".into()),
        );
        return;
    };
    let decode = || {
        let mut r: Response = serde_json::from_str(&text).map_err(|e| e.to_string())?;
        if let (Response::Done { result, .. }, Some(c)) = (&mut r, &columns) {
            result.put_packed(c).map_err(|e| e.to_string())?;
        }
        Ok::<Response, String>(r)
    };
    let parsed = if columns.is_some() || text.len() >= MEASURED_MESSAGE_BYTES {
        measured("imu-lab:job-read", decode)
    } else {
        decode()
    };
    let response: Response = match parsed {
        Ok(r) => r,
        Err(e) => {
            let id = serde_json::from_str::<serde_json::Value>(&text)
                .ok()
                .and_then(|v| v.get("id").and_then(serde_json::Value::as_u64));
            let err = WorkerError::Protocol(e);
            match id.and_then(|id| inner.borrow_mut().pending.remove(&id)) {
                Some(p) => {
                    let _ = p.done.send(Err(err));
                }
                None => fail_all(weak, err),
            }
            return;
        }
    };
    match response {
        Response::Ready => {
            let (worker, queue) = {
                let mut i = inner.borrow_mut();
                i.ready = true;
                (i.worker.clone(), std::mem::take(&mut i.queue))
            };
            if let Some(w) = worker {
                for message in queue {
                    message.post(&w);
                }
            }
        }
        Response::Progress {
            id,
            fraction,
            stage,
        } => {
            // Call the callback without holding the borrow: it may start or cancel jobs.
            let cb = inner
                .borrow_mut()
                .pending
                .get_mut(&id)
                .and_then(|p| p.on_progress.take());
            if let Some(mut cb) = cb {
                cb(fraction, &stage);
                if let Some(p) = inner.borrow_mut().pending.get_mut(&id) {
                    p.on_progress = Some(cb);
                }
            }
        }
        Response::Done { id, result } => {
            let p = inner.borrow_mut().pending.remove(&id);
            if let Some(p) = p {
                let _ = p.done.send(Ok(result));
            }
        }
        Response::Failed { id, message } => {
            let p = inner.borrow_mut().pending.remove(&id);
            if let Some(p) = p {
                let _ = p.done.send(Err(WorkerError::Failed(message)));
            }
        }
    }
}
