//! The app's modules import one way (issue 18, "make the arrows point one way"): the screens sit on top of
//! the app state, storage, sources, worker and plots, and none of those imports a screen. Only the app's
//! root (`src/app.rs`, which mounts the screens) and the screens themselves may name `crate::screens`.
//! Native: reads the source tree.

#![cfg(not(target_arch = "wasm32"))]

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn nothing_below_the_screens_imports_a_screen() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    assert!(
        files.len() > 20,
        "found only {} files in {src:?}",
        files.len()
    );
    let screens = src.join("screens");
    let root = src.join("app.rs");
    let lib = src.join("lib.rs");
    let mut upward = Vec::new();
    for f in files {
        if f.starts_with(&screens) || f == root || f == lib {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        for (i, line) in text.lines().enumerate() {
            if line.contains("crate::screens") || line.contains("imu_lab_web::screens") {
                upward.push(format!("{}:{}: {}", f.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(
        upward.is_empty(),
        "modules below the screens import a screen:\n{}",
        upward.join("\n")
    );
}
