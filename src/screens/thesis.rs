//! "Thesis ch. 6" screen: the thesis's figures 6.1-6.12 drawn from the same simulated runs as
//! `imu-lab reproduce` (docs/thesis-reproduction.md), computed in the worker (`ThesisFigures` job,
//! `imu_core::simulation::thesis_figures`) with a progress bar and Cancel. Each figure is one axis: the ideal
//! reading (simulator truth in the body frame), the raw measurement and the measurement corrected by the thesis
//! method and by the improved one (6.1-6.9); the true position against the thesis pipeline's (6.10-6.12). Each
//! has its thesis number as caption and a text alternative with the RMS difference from the ideal.

use std::sync::Arc;

use imu_core::simulation::thesis_figures::{Figure, FigureOptions};
use imu_core::simulation::thesis_tables::EntryTable;
use leptos::html::Canvas;
use leptos::prelude::*;

use super::thesis_state::use_thesis_state;
use crate::plot::alt_text::num;
use crate::plot::{decimate, draw_series, Layer, LayerStyle, PlotCanvas, SeriesSpec};
use crate::worker::{Job, JobResult};

/// Pixel columns of a figure's min/max buckets (the canvas is 640 px wide).
const COLUMNS: usize = 600;

/// The experiments and the figures each one draws (indices into the 12 figures).
const SECTIONS: [(&str, &str, [usize; 3]); 4] = [
    (
        "6.3.1 Magnetometer",
        "20000 tumbling samples at 200 Hz, 20 dB SNR; thesis EKF from the data centroid.",
        [0, 1, 2],
    ),
    (
        "6.3.2 Gyrometer",
        "20000 rotation samples at 200 Hz, 20 dB SNR, against the magnetometer's true model.",
        [3, 4, 5],
    ),
    (
        "6.3.3 Accelerometer",
        "Six still poses at 1000 Hz, 20 dB SNR.",
        [6, 7, 8],
    ),
    (
        "6.4 Distance",
        "1 m stop-and-go along x, 3 legs, 200 Hz, sensors calibrated.",
        [9, 10, 11],
    ),
];

/// The run options the screen offers: as the reproduction, or fewer passes for a quick look.
fn options(quick: bool) -> FigureOptions {
    if quick {
        FigureOptions {
            mag_passes: 30,
            gyro_passes: 30,
            ..FigureOptions::default()
        }
    } else {
        FigureOptions::default()
    }
}

/// "ideal ... ; raw 24.2 uT RMS from the ideal; thesis EKF (300 passes) 2.19 uT; ...": what the figure shows in numbers.
fn figure_text(f: &Figure) -> String {
    let parts: Vec<String> = f
        .traces
        .iter()
        .skip(1)
        .map(|t| format!("{} {} {}", t.name, num(t.rms_vs_ideal), f.unit))
        .collect();
    format!(
        "Figure {}, {} over {} s: RMS difference from the {}: {}.",
        f.number,
        f.title,
        num(f.t_s.last().copied().unwrap_or(0.0) - f.t_s.first().copied().unwrap_or(0.0)),
        f.traces.first().map(|t| t.name.as_str()).unwrap_or("ideal"),
        parts.join("; ")
    )
}

/// Draws one figure with its `N` traces as the plot's channels.
fn draw_n<const N: usize>(canvas: &web_sys::HtmlCanvasElement, f: &Figure) {
    let values: Vec<[f64; N]> = (0..f.t_s.len())
        .map(|i| std::array::from_fn(|k| f.traces[k].values.get(i).copied().unwrap_or(f64::NAN)))
        .collect();
    let buckets = decimate(&f.t_s, &values, COLUMNS);
    let names: [&str; N] = std::array::from_fn(|k| f.traces[k].name.as_str());
    let title = format!("Fig. {} {}", f.number, f.title);
    let spec = SeriesSpec {
        title: &title,
        unit: &f.unit,
        channels: names,
        x_range: None,
    };
    let _ = draw_series(
        canvas,
        &spec,
        &[Layer {
            name: "",
            style: LayerStyle::Solid,
            buckets: &buckets,
        }],
    );
}

fn draw_figure(canvas: &web_sys::HtmlCanvasElement, f: &Figure) {
    match f.traces.len() {
        1 => draw_n::<1>(canvas, f),
        2 => draw_n::<2>(canvas, f),
        3 => draw_n::<3>(canvas, f),
        _ => draw_n::<4>(canvas, f),
    }
}

/// One experiment's entry table (`thesis_tables`): every entry of the matrix and the bias, per column, with
/// the bias unit in each column's heading. Its cells do not wrap: on a narrow screen the table scrolls
/// sideways inside its box (the page does not).
fn entry_table_view(t: &EntryTable) -> impl IntoView {
    let id = format!(
        "thesis-table-{}",
        t.section.split(' ').next().unwrap_or("").replace('.', "-")
    );
    let digits = t.digits;
    let rows = t.row_names();
    let failed: Vec<(String, String)> = t
        .columns
        .iter()
        .filter(|c| c.entries.is_none())
        .map(|c| (c.heading.clone(), c.why.clone()))
        .collect();
    let columns = t.columns.clone();
    let bias = t.bias.clone();
    view! {
        <p class="hint table-caption">{format!("{}, entry by entry, this run's own numbers: the truth the simulator used, the thesis's printed values, the methods run here (matrix dimensionless; {bias} in the unit under each heading; on a narrow screen the table scrolls sideways).", t.section)}</p>
        <div class="table-scroll" style="overflow-x: auto; max-width: 100%" tabindex="0" role="region"
            aria-label=format!("{}: estimated against true entries", t.section)>
            <table class="entry-table" id=id style="white-space: nowrap">
                <thead><tr>
                    <th scope="col">"entry"</th>
                    {columns.iter().map(|c| view! { <th scope="col">{c.heading.clone()}<br/><small>{format!("{bias} in {}", c.bias_unit)}</small></th> }).collect_view()}
                </tr></thead>
                <tbody>
                    {rows.into_iter().enumerate().map(|(i, name)| view! {
                        <tr>
                            <th scope="row">{name}</th>
                            {columns.iter().map(|c| view! {
                                <td style="text-align: right; font-family: ui-monospace, monospace; padding: 0 0.4rem">{c.entries.map(|e| format!("{:.*}", digits, e[i])).unwrap_or_else(|| "-".into())}</td>
                            }).collect_view()}
                        </tr>
                    }).collect_view()}
                </tbody>
            </table>
        </div>
        {failed.into_iter().map(|(h, why)| view! { <p class="hint table-why"><em>{h}</em>": "{why}</p> }).collect_view()}
    }
}

#[component]
pub fn ThesisScreen() -> impl IntoView {
    // Figures and the running job live in the app (`thesis_state`): leaving the tab keeps both.
    let ts = use_thesis_state();
    let (quick, result, job) = (ts.quick, ts.result, ts.job);
    let set_result = move |r| {
        let _ = result.try_set(r);
    };
    let canvases: [NodeRef<Canvas>; 12] = std::array::from_fn(|_| NodeRef::new());

    let run = move |_| {
        let q = quick.get_untracked();
        let figures = Job::ThesisFigures {
            options: options(q),
        };
        job.start(figures, None, move |r| {
            let r = r.and_then(|r| match r {
                JobResult::ThesisFigures { figures } => Ok(figures),
                _ => Err(
                    "the worker answered the figures request with something else; reload the page"
                        .into(),
                ),
            });
            let _ = ts.result_quick.try_set(q);
            set_result(Some(r.map(Arc::new)));
        });
    };

    Effect::new(move |_| {
        let Some(Ok(r)) = result.get() else { return };
        for (node, f) in canvases.iter().zip(&r.figures) {
            if let Some(c) = node.get() {
                draw_figure(&c, f);
            }
        }
    });

    let ready = move || matches!(result.get(), Some(Ok(_)));
    let figure = move |i: usize| {
        let caption = move || {
            result.with(|r| match r {
                Some(Ok(r)) => r
                    .figures
                    .get(i)
                    .map(|f| f.caption.clone())
                    .unwrap_or_default(),
                _ => String::new(),
            })
        };
        let text = move || {
            result.with(|r| match r {
                Some(Ok(r)) => r.figures.get(i).map(figure_text).unwrap_or_default(),
                _ => String::new(),
            })
        };
        view! {
            <div class="thesis-figure">
                <PlotCanvas id=format!("thesis-fig-6-{}", i + 1) node_ref=canvases[i] />
                <p class="caption">{caption}</p>
                <p class="hint figure-text" id=format!("thesis-fig-6-{}-text", i + 1)>{text}</p>
            </div>
        }
    };

    view! {
        <section class="screen thesis">
            <h2>"Thesis ch. 6"</h2>
            <p class="hint">
                "The thesis's figures 6.1-6.12, drawn from the same simulated runs as docs/thesis-reproduction.md "
                "(imu-lab reproduce, seed 1): per axis, the ideal reading (the simulator's truth in the body frame), the raw "
                "measurement, and the measurement corrected by the thesis method and by the improved one; for 6.4 the "
                "true position against the thesis pipeline's. Colours: red ideal (truth), green raw, blue thesis, grey improved."
            </p>
            <div class="toolbar">
                <label>"passes "
                    <select id="thesis-passes" style="max-width: 100%" prop:value=move || if quick.get() { "quick" } else { "full" }
                        on:change=move |ev| quick.set(event_target_value(&ev) == "quick")>
                        <option value="full" selected=move || !quick.get()>"as reproduced (EKF 300 / 1000)"</option>
                        <option value="quick" selected=move || quick.get()>"quick look (EKF 30 / 30)"</option>
                    </select>
                </label>
                <button id="thesis-run" disabled=move || job.running.get() on:click=run>"Run"</button>
                {job.progress_view("thesis", move |e| set_result(Some(Err(e))))}
            </div>
            {move || match result.get() {
                None => view! { <p class="hint">"Press Run to simulate the four experiments and draw the figures (the thesis gyro EKF's 1000 passes take a while; pick the quick look to see them sooner)."</p> }.into_any(),
                Some(Err(e)) => view! { <p class="error" role="alert">{e}</p> }.into_any(),
                Some(Ok(r)) => view! {
                    <p class="hint" id="thesis-run-kind">{move || if ts.result_quick.get() {
                        "These figures are the quick look's (EKF 30 / 30 passes)."
                    } else {
                        "These figures are the reproduction's (EKF 300 / 1000 passes)."
                    }}</p>
                    <ul class="hint" id="thesis-notes">
                        {r.notes.iter().map(|n| view! { <li>{n.clone()}</li> }).collect_view()}
                    </ul>
                }.into_any(),
            }}
            <div id="thesis-figures" hidden=move || !ready()>
                {SECTIONS.into_iter().map(|(heading, what, idx)| view! {
                    <h3>{heading}</h3>
                    <p class="hint">{what}</p>
                    <div class="plots">
                        {idx.into_iter().map(figure).collect_view()}
                    </div>
                    {move || result.with(|r| match r {
                        Some(Ok(r)) => r
                            .tables
                            .iter()
                            .find(|t| t.section == heading)
                            .map(|t| entry_table_view(t).into_any())
                            .unwrap_or_else(|| ().into_any()),
                        _ => ().into_any(),
                    })}
                }).collect_view()}
            </div>
        </section>
    }
}
