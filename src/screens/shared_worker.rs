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

/// A screen's worker job (Position's track, Thesis's figures): the screen's worker (spawned on first use),
/// the fraction done with its stage, and whether a job runs.
#[derive(Clone, Copy)]
pub struct ScreenJob {
    client: StoredValue<Option<WorkerClient>, LocalStorage>,
    /// Fraction done (0-1) and the stage's words, while a job runs.
    pub progress: RwSignal<Option<(f64, String)>>,
    pub running: RwSignal<bool>,
}

impl Default for ScreenJob {
    fn default() -> Self {
        ScreenJob {
            client: StoredValue::new_local(None),
            progress: RwSignal::new(None),
            running: RwSignal::new(false),
        }
    }
}

impl ScreenJob {
    /// Runs `job` in the screen's worker, its stages shown as "`label`: stage" (or bare without a label),
    /// and hands the answer (or why there is none, as a sentence) to `done`.
    pub fn start(
        self,
        job: crate::worker::Job,
        label: Option<&'static str>,
        done: impl FnOnce(Result<crate::worker::JobResult, String>) + 'static,
    ) {
        let c = match worker(self.client) {
            Ok(c) => c,
            Err(e) => {
                done(Err(e));
                return;
            }
        };
        let stage = move |s: &str| match label {
            Some(l) => format!("{l}: {s}"),
            None => s.to_string(),
        };
        self.running.set(true);
        self.progress.set(Some((0.0, stage("starting"))));
        let progress = self.progress;
        leptos::task::spawn_local(async move {
            let r = c
                .run(job, move |f, s| progress.set(Some((f, stage(s)))))
                .await
                .map_err(|e| e.to_string());
            done(r);
            self.progress.set(None);
            self.running.set(false);
        });
    }

    /// Stops the running job (the worker is ended and respawned on the next job).
    pub fn cancel(self) -> Result<(), String> {
        match self.client.get_value() {
            Some(c) => c.cancel().map_err(|e| e.to_string()),
            None => Ok(()),
        }
    }

    /// The progress bar with its stage and Cancel while a job runs (ids `{prefix}-progress`,
    /// `{prefix}-cancel`); a failed cancel goes to `on_error`.
    pub fn progress_view(
        self,
        prefix: &'static str,
        on_error: impl Fn(String) + Copy + Send + Sync + 'static,
    ) -> impl IntoView {
        move || {
            self.progress.get().map(|(f, stage)| {
                view! {
                    <span class="progress">
                        <progress id=format!("{prefix}-progress") max="1" value=f></progress>
                        <span class="stage">{format!("{:.0}% {stage}", f * 100.0)}</span>
                        <button id=format!("{prefix}-cancel") on:click=move |_| {
                            if let Err(e) = self.cancel() {
                                on_error(e);
                            }
                        }>"Cancel"</button>
                    </span>
                }
            })
        }
    }
}
