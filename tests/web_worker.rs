//! Worker jobs in headless Chromium: the job dispatcher (the code the worker binary runs) on a real simulated
//! tumble, and the page-side WorkerClient against a protocol-speaking JS worker (tests/js/fake_worker.js):
//! round trip with progress, cancel = terminate + respawn, a broken worker script. The Trunk-built worker
//! itself (dist/worker_loader.js) is exercised by the end-to-end test.
#![cfg(target_arch = "wasm32")]

use imu_core::simulation::{simulate, Distortions, Noise, Scenario, SimConfig};
use imu_lab_web::source::runner::sleep_ms;
use imu_lab_web::worker::server::handle_request;
use imu_lab_web::worker::{
    run_job, Job, JobResult, RecordingData, Request, Response, WorkerClient, WorkerError,
};
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::prelude::*;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen(module = "/tests/js/fake_worker.js")]
extern "C" {
    fn fake_worker_url() -> String;
    fn broken_worker_url() -> String;
}

#[wasm_bindgen_test]
fn mag_job_in_wasm_recovers_the_thesis_bias_with_progress() {
    let cfg = SimConfig {
        scenario: Scenario::Tumble,
        rate_hz: 100.0,
        duration_s: 20.0,
        noise: Noise::None,
        distortions: Distortions::thesis(),
        ..SimConfig::default()
    };
    let sim = simulate(&cfg).unwrap();
    let job = Job::CalibrateMag {
        recording: RecordingData::from(&sim.recording),
        method: imu_core::Method::Improved,
        field_ut: 52.0854,
        max_passes: 300,
        ekf_start: Default::default(),
    };
    let text = serde_json::to_string(&Request { id: 3, job }).unwrap();
    let mut out = Vec::new();
    handle_request(&text, &mut |r| out.push(r));
    assert!(out
        .iter()
        .any(|r| matches!(r, Response::Progress { id: 3, .. })));
    let Some(Response::Done {
        id: 3,
        result:
            JobResult::Mag {
                calibration,
                quality,
                ..
            },
    }) = out.last().cloned()
    else {
        panic!("expected Done(Mag), got {:?}", out.last())
    };
    let err = (calibration.model.bias - sim.truth.distortions.mag.bias).norm();
    assert!(err < 0.05, "bias error {err} uT");
    assert!(quality.spread_pct < 0.5);
    assert!(matches!(
        run_job(
            Job::Ping {
                echo: "x".into(),
                steps: 2
            },
            &mut imu_core::Silent
        ),
        Ok(JobResult::Pong { .. })
    ));
}

#[wasm_bindgen_test]
async fn client_round_trip_with_progress() {
    let client = WorkerClient::spawn_at(&fake_worker_url()).unwrap();
    let seen = Rc::new(RefCell::new(Vec::new()));
    let s = seen.clone();
    // Sent before the worker is ready: queued, then delivered.
    let r = client
        .run(
            Job::Ping {
                echo: "hello".into(),
                steps: 20,
            },
            move |f, stage| s.borrow_mut().push((f, stage.to_string())),
        )
        .await;
    assert_eq!(
        r,
        Ok(JobResult::Pong {
            echo: "hello".into()
        })
    );
    {
        let seen = seen.borrow();
        assert_eq!(seen.len(), 20);
        assert!(seen.windows(2).all(|w| w[1].0 > w[0].0));
        assert_eq!(seen[19], (1.0, "ping 20/20".to_string()));
    }
    assert_eq!(client.pending(), 0);
    assert!(client.is_ready());

    let e = client
        .run(
            Job::CalibrateMag {
                recording: RecordingData::default(),
                method: imu_core::Method::Thesis,
                field_ut: 50.0,
                max_passes: 1,
                ekf_start: Default::default(),
            },
            |_, _| {},
        )
        .await;
    assert_eq!(
        e,
        Err(WorkerError::Failed(
            "the fake worker only runs ping jobs".into()
        ))
    );
}

#[wasm_bindgen_test]
async fn cancel_terminates_and_respawns() {
    let client = WorkerClient::spawn_at(&fake_worker_url()).unwrap();
    let progress = Rc::new(RefCell::new(0usize));
    let p = progress.clone();
    let c = client.clone();
    let job =
        wasm_bindgen_futures::JsFuture::from(wasm_bindgen_futures::future_to_promise(async move {
            let r = c
                .run(
                    Job::Ping {
                        echo: "long".into(),
                        steps: 100_000,
                    },
                    move |_, _| *p.borrow_mut() += 1,
                )
                .await;
            Ok(JsValue::from_bool(r == Err(WorkerError::Cancelled)))
        }));
    for _ in 0..400 {
        if *progress.borrow() >= 3 {
            break;
        }
        sleep_ms(5).await;
    }
    assert!(*progress.borrow() >= 3, "the job was running");
    client.cancel().unwrap();
    assert_eq!(
        job.await.unwrap(),
        JsValue::TRUE,
        "the running job resolved Cancelled"
    );
    assert_eq!(client.spawned(), 2);
    let after = *progress.borrow();
    sleep_ms(50).await;
    assert_eq!(
        *progress.borrow(),
        after,
        "no progress arrives from the terminated worker"
    );
    let r = client
        .run(
            Job::Ping {
                echo: "again".into(),
                steps: 3,
            },
            |_, _| {},
        )
        .await;
    assert_eq!(
        r,
        Ok(JobResult::Pong {
            echo: "again".into()
        })
    );
}

#[wasm_bindgen_test]
async fn broken_worker_script_is_reported() {
    let client = WorkerClient::spawn_at(&broken_worker_url()).unwrap();
    let r = client
        .run(
            Job::Ping {
                echo: "x".into(),
                steps: 1,
            },
            |_, _| {},
        )
        .await;
    match r {
        Err(WorkerError::Crashed(msg)) => assert!(msg.contains("broken"), "{msg}"),
        other => panic!("expected Crashed, got {other:?}"),
    }
    assert!(WorkerError::Crashed("x".into())
        .to_string()
        .contains("run it again"));
}
