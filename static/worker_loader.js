// Starts the calculation worker (src/bin/worker.rs): loads wasm-bindgen's no-modules glue (worker.js) and
// initialises it with one options object, the form wasm-bindgen 0.2.130 asks for (Trunk's own loader shim
// passes a bare path, which logs "using deprecated parameters for the initialization function").
importScripts('./worker.js');
wasm_bindgen({ module_or_path: './worker_bg.wasm' });
