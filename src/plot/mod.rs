//! Plots: decimated buffers (min/max per pixel column), time series and x-y paths drawn with plotters on
//! `<canvas>`, a draggable 3D scatter with sphere coverage, PNG export, and the `<canvas>` component that
//! carries a plot with its PNG button.
//!
//! Plots are redrawn on animation frames (`crate::state::AppState::frame`), never on every sample, and
//! when their canvas's displayed size changes: each is drawn at that size times devicePixelRatio
//! (`plot_size`, `resize`), with its fonts, lines and margins in CSS px.

pub mod alt_text;
pub mod canvas;
pub mod caption;
pub mod context;
pub mod decimate;
pub mod legend_layout;
pub mod live_plot;
pub mod plot_size;
pub mod png;
pub mod raster;
pub mod resize;
pub mod scatter3d;
pub mod sticky_range;
pub mod ticks;
pub mod time_series;

pub use canvas::PlotCanvas;
pub use decimate::{decimate, Bucket, MinMaxBuffer};
pub use live_plot::{LiveLayer, LivePlot, PlotArea};
pub use scatter3d::{draw_scatter, Coverage, PointSet, ScatterSpec, View3d};
pub use time_series::{draw_path, draw_series, Layer, LayerStyle, PlotError, SeriesSpec};
