//! The worker side of the protocol, independent of the browser: parse a request, run it, emit responses
//! (progress throttled). `src/bin/worker.rs` wires this to `postMessage`.

use super::dispatch::run_job;
use super::protocol::{Request, Response};
use imu_core::progress::Progress;

/// Forwards solver progress to `post`, at most about one message per 1% of the job or when the kind of stage
/// changes (the stage text without its numbers), so a 1000-iteration PSO does not flood the page.
pub struct ThrottledProgress<'a> {
    id: u64,
    post: &'a mut dyn FnMut(Response),
    last_fraction: f64,
    last_kind: Option<String>,
    /// Messages posted so far.
    pub posted: usize,
}

impl<'a> ThrottledProgress<'a> {
    pub fn new(id: u64, post: &'a mut dyn FnMut(Response)) -> Self {
        ThrottledProgress {
            id,
            post,
            last_fraction: f64::NEG_INFINITY,
            last_kind: None,
            posted: 0,
        }
    }
}

fn stage_kind(stage: &str) -> String {
    stage
        .chars()
        .filter(|c| !c.is_ascii_digit() && *c != '/' && *c != '.')
        .collect()
}

impl Progress for ThrottledProgress<'_> {
    fn report(&mut self, fraction: f64, stage: &str) -> bool {
        let fraction = if fraction.is_finite() {
            fraction.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let kind = stage_kind(stage);
        let new_kind = self.last_kind.as_deref() != Some(kind.as_str());
        if new_kind
            || fraction >= self.last_fraction + 0.01
            || (fraction >= 1.0 && self.last_fraction < 1.0)
        {
            (self.post)(Response::Progress {
                id: self.id,
                fraction,
                stage: stage.to_string(),
            });
            self.last_fraction = fraction;
            self.last_kind = Some(kind);
            self.posted += 1;
        }
        true
    }
}

/// Handles one request (JSON text) and posts its responses: progress, then `Done` or `Failed`.
pub fn handle_request(text: &str, post: &mut dyn FnMut(Response)) {
    if let Some(request) = parse_request(text, post) {
        run_request(request, post);
    }
}

/// Handles a request whose recording came packed beside its JSON text (`super::packed`; the page sends
/// big recordings so, as a transferred `Float64Array`).
pub fn handle_packed_request(text: &str, columns: &[f64], post: &mut dyn FnMut(Response)) {
    let Some(mut request) = parse_request(text, post) else {
        return;
    };
    match request.job.put_packed(columns) {
        Ok(()) => run_request(request, post),
        Err(e) => post(Response::Failed {
            id: request.id,
            message: e.to_string(),
        }),
    }
}

fn parse_request(text: &str, post: &mut dyn FnMut(Response)) -> Option<Request> {
    match serde_json::from_str(text) {
        Ok(r) => Some(r),
        Err(e) => {
            let id = serde_json::from_str::<serde_json::Value>(text)
                .ok()
                .and_then(|v| v.get("id").and_then(serde_json::Value::as_u64))
                .unwrap_or(0);
            post(Response::Failed {
                id,
                message: format!(
                    "the worker could not read the request ({e}): reload the page so the page and the worker are the \
                     same version"
                ),
            });
            None
        }
    }
}

fn run_request(request: Request, post: &mut dyn FnMut(Response)) {
    let id = request.id;
    let result = {
        let mut progress = ThrottledProgress::new(id, post);
        run_job(request.job, &mut progress)
    };
    post(match result {
        Ok(result) => Response::Done { id, result },
        Err(message) => Response::Failed { id, message },
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::worker::protocol::{Job, JobResult};

    #[test]
    fn ping_round_trip_with_throttled_progress() {
        let req = serde_json::to_string(&Request {
            id: 7,
            job: Job::Ping {
                echo: "hi".into(),
                steps: 1000,
            },
        })
        .unwrap();
        let mut out = Vec::new();
        handle_request(&req, &mut |r| out.push(r));
        let progress: Vec<f64> = out
            .iter()
            .filter_map(|r| match r {
                Response::Progress {
                    id: 7, fraction, ..
                } => Some(*fraction),
                _ => None,
            })
            .collect();
        // 1000 reports thinned to one per 1%: 100 messages, increasing, ending at 1.
        assert_eq!(progress.len(), 100, "{progress:?}");
        assert!(progress.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(*progress.last().unwrap(), 1.0);
        assert_eq!(
            out.last(),
            Some(&Response::Done {
                id: 7,
                result: JobResult::Pong { echo: "hi".into() }
            })
        );
    }

    #[test]
    fn a_packed_recording_gives_the_same_result_as_the_json_one() {
        let (recording, _) = crate::worker::dispatch::tests::tumble();
        let job = Job::CalibrateMag {
            recording,
            method: imu_core::calibration::Method::Improved,
            field_ut: 52.0854,
            max_passes: 50,
            ekf_start: Default::default(),
        };
        let mut whole = Vec::new();
        let text = serde_json::to_string(&Request {
            id: 3,
            job: job.clone(),
        })
        .unwrap();
        handle_request(&text, &mut |r| whole.push(r));
        let mut light = job;
        let columns = light.take_packed().expect("2000 samples are sent packed");
        let text = serde_json::to_string(&Request { id: 3, job: light }).unwrap();
        let mut packed = Vec::new();
        handle_packed_request(&text, &columns, &mut |r| packed.push(r));
        assert!(
            matches!(whole.last(), Some(Response::Done { id: 3, .. })),
            "{:?}",
            whole.last()
        );
        assert_eq!(whole.last(), packed.last());
        // A broken layout fails the job with a sentence, not the worker.
        let mut out = Vec::new();
        handle_packed_request(&text, &columns[..10], &mut |r| out.push(r));
        assert!(
            matches!(&out[..], [Response::Failed { id: 3, message }] if message.contains("reload the page"))
        );
    }

    #[test]
    fn unreadable_request_fails_with_its_id() {
        let mut out = Vec::new();
        handle_request(r#"{"id": 12, "job": {"kind": "warp_drive"}}"#, &mut |r| {
            out.push(r)
        });
        assert_eq!(out.len(), 1);
        match &out[0] {
            Response::Failed { id: 12, message } => {
                assert!(message.contains("reload the page"), "{message}")
            }
            other => panic!("expected Failed, got {other:?}"),
        }
        out.clear();
        handle_request("not json", &mut |r| out.push(r));
        assert!(matches!(out[0], Response::Failed { id: 0, .. }));
    }
}
