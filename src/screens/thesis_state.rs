//! The Thesis screen's state, held by the app (provided as a context by `app::App`): finished figures and
//! a running run outlive the screen, so leaving the tab neither erases the figures nor orphans a run
//! (issue 18 item 4: a run left at 20 % now finishes and is there on return).

use std::sync::Arc;

use imu_core::simulation::thesis_figures::ThesisFigures;
use leptos::prelude::*;

use super::shared_worker::ScreenJob;

/// Everything the Thesis screen keeps. `Copy`; created once with the app.
#[derive(Clone, Copy)]
pub struct ThesisState {
    /// The quick look (EKF 30 / 30 passes) rather than the reproduction's passes.
    pub quick: RwSignal<bool>,
    pub result: RwSignal<Option<Result<Arc<ThesisFigures>, String>>>,
    /// Whether the shown figures are the quick look's.
    pub result_quick: RwSignal<bool>,
    pub job: ScreenJob,
}

impl ThesisState {
    pub fn new() -> Self {
        ThesisState {
            quick: RwSignal::new(false),
            result: RwSignal::new(None),
            result_quick: RwSignal::new(false),
            job: ScreenJob::default(),
        }
    }
}

impl Default for ThesisState {
    fn default() -> Self {
        Self::new()
    }
}

/// The Thesis state from context (provided by `app::App`); a fresh one outside the app.
pub fn use_thesis_state() -> ThesisState {
    use_context::<ThesisState>().unwrap_or_default()
}
