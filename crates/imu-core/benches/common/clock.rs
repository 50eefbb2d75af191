//! The benchmarks' wall clock, shared by the native benches and their wasm twins.

/// Wall clock in ms: `Instant` natively, `Date.now()` in the browser (wasm32 has no `Instant`).
pub fn now_ms() -> f64 {
    #[cfg(not(target_arch = "wasm32"))]
    {
        use std::sync::OnceLock;
        use std::time::Instant;
        static START: OnceLock<Instant> = OnceLock::new();
        START.get_or_init(Instant::now).elapsed().as_secs_f64() * 1e3
    }
    #[cfg(target_arch = "wasm32")]
    {
        js_sys::Date::now()
    }
}
