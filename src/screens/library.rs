//! Library screen: the calibrations saved in this browser (localStorage, `crate::storage`): list with name,
//! date, board, method and quality; select the active one; rename; delete; export `.json`; import a file
//! (a bad file is rejected with the reason and the library is unchanged); share link with a copy button;
//! Delete offers Undo; storage errors shown.

use leptos::prelude::*;
use wasm_bindgen::JsCast;

use crate::state::use_app_state;
use crate::storage::{Deleted, Library, LibraryEntry, LibraryError, LocalStorage};

/// The page's library in localStorage.
pub fn open_library() -> Result<Library<LocalStorage>, LibraryError> {
    Ok(Library::new(LocalStorage::open()?))
}

/// The file picked in the `<input type="file">` that fired `ev`; the input is cleared so picking the
/// same file again fires again.
pub fn take_picked_file(ev: &web_sys::Event) -> Option<web_sys::File> {
    let input = ev
        .target()
        .and_then(|t| t.dyn_into::<web_sys::HtmlInputElement>().ok())?;
    let file = input.files().and_then(|f| f.get(0))?;
    input.set_value("");
    Some(file)
}

/// The bytes of a file the user picked, or the sentence to show.
pub async fn read_file_bytes(file: &web_sys::File) -> Result<Vec<u8>, String> {
    crate::source::file::read_file(file)
        .await
        .map_err(|e| e.to_string())
}

/// Makes the library's active calibration the app's active one (on page open and after changes).
pub fn load_active_from_library() -> Result<(), LibraryError> {
    let state = use_app_state();
    match open_library()?.active()? {
        Some((entry, set)) => state.set_active(Some(entry.id), Some(set)),
        None => state.set_active(None, None),
    }
    Ok(())
}

/// The quality figures of an entry, one readable line each with the unit it is in (`quality_labels`: the
/// measured unit for figures computed on raw counts, as the entry's file says).
fn quality_lines(e: &LibraryEntry) -> Vec<String> {
    let set = imu_core::calibration::calibration_file::from_json(&e.calibration).ok();
    super::quality_labels::entry_lines(&e.quality, set.as_ref())
}

/// The calibration's own date (its newest sensor's), else the date it was saved here.
fn entry_date(e: &LibraryEntry) -> String {
    imu_core::calibration::calibration_file::from_json(&e.calibration)
        .ok()
        .map(|c| crate::provenance::calibration_date(&c))
        .filter(|d| !d.is_empty())
        .unwrap_or_else(|| crate::provenance::short_date(&e.date))
}

/// Puts `text` on the clipboard (`navigator.clipboard.writeText`); the sentence says why not.
async fn copy_to_clipboard(text: &str) -> Result<(), String> {
    use js_sys::Reflect;
    let nav = Reflect::get(&js_sys::global(), &"navigator".into()).map_err(|_| "no navigator")?;
    let clip = Reflect::get(&nav, &"clipboard".into()).map_err(|_| "no clipboard")?;
    if clip.is_undefined() || clip.is_null() {
        return Err("this page has no clipboard access (it needs https or localhost)".into());
    }
    let write: js_sys::Function = Reflect::get(&clip, &"writeText".into())
        .ok()
        .and_then(|f| f.dyn_into().ok())
        .ok_or("the clipboard cannot write text")?;
    let p: js_sys::Promise = write
        .call1(&clip, &text.into())
        .map_err(|e| crate::storage::js_error_text(&e))?
        .dyn_into()
        .map_err(|_| "the clipboard did not answer")?;
    wasm_bindgen_futures::JsFuture::from(p)
        .await
        .map(|_| ())
        .map_err(|e| crate::storage::js_error_text(&e))
}

#[component]
pub fn LibraryScreen() -> impl IntoView {
    let state = use_app_state();
    let (notice, set_notice) = signal(None::<String>);
    let (error, set_error) = signal(None::<String>);
    let (share, set_share) = signal(None::<(String, String)>);
    // The entry deleted last, offered back with Undo until the next change.
    let (undo, set_undo) = signal(None::<Deleted>);
    let (copied, set_copied) = signal(None::<String>);
    let entries = Memo::new(move |_| {
        state.library_version.track();
        open_library()
            .and_then(|l| l.entries())
            .map_err(|e| e.to_string())
    });
    let changed = move |ok: String| {
        set_undo.set(None);
        set_error.set(None);
        set_notice.set(Some(ok));
        state.library_version.update(|v| *v += 1);
        if let Err(e) = load_active_from_library() {
            set_error.set(Some(e.to_string()));
        }
    };
    let fail = move |e: LibraryError| {
        set_notice.set(None);
        set_error.set(Some(e.to_string()));
    };

    let on_import = move |ev: web_sys::Event| {
        let Some(file) = take_picked_file(&ev) else {
            return;
        };
        leptos::task::spawn_local(async move {
            let name = file.name();
            match read_file_bytes(&file).await {
                Err(e) => {
                    set_notice.set(None);
                    set_error.set(Some(e));
                }
                Ok(bytes) => match open_library().and_then(|mut l| l.import_file(&bytes)) {
                    Ok(id) => changed(format!("imported {name} as {id}")),
                    Err(e) => {
                        set_notice.set(None);
                        set_error.set(Some(format!("{name} was not imported: {e}")));
                    }
                },
            }
        });
    };

    let reset = move |_| match open_library().and_then(|mut l| l.reset()) {
        Ok(()) => changed("the library was reset: it is empty now".into()),
        Err(e) => fail(e),
    };

    let row = move |e: LibraryEntry| {
        let id = e.id.clone();
        let is_active = {
            let id = id.clone();
            move || state.active_id.get().as_deref() == Some(id.as_str())
        };
        let (renaming, set_renaming) = signal(false);
        let (new_name, set_new_name) = signal(e.name.clone());
        let select = {
            let id = id.clone();
            move |_| {
                let target = if state.active_id.get_untracked().as_deref() == Some(id.as_str()) {
                    None
                } else {
                    Some(id.as_str())
                };
                match open_library().and_then(|mut l| l.set_active(target)) {
                    Ok(()) => changed(match target {
                        Some(t) => format!("{t} is applied to the live data"),
                        None => "no calibration is applied".into(),
                    }),
                    Err(e) => fail(e),
                }
            }
        };
        let save_name = {
            let id = id.clone();
            move |_: ()| match open_library()
                .and_then(|mut l| l.rename(&id, &new_name.get_untracked()))
            {
                Ok(()) => {
                    set_renaming.set(false);
                    changed(format!("renamed {id}"));
                }
                Err(e) => fail(e),
            }
        };
        let delete = {
            let id = id.clone();
            move |_| match open_library().and_then(|mut l| l.delete(&id)) {
                Ok(gone) => {
                    let name = gone.entry.name.clone();
                    changed(format!("deleted \"{name}\" ({id})"));
                    set_undo.set(Some(gone));
                }
                Err(e) => fail(e),
            }
        };
        let export = {
            let id = id.clone();
            move |_| match open_library().and_then(|l| l.export(&id)) {
                Ok(f) => match crate::source::file::download(&f) {
                    Ok(()) => {
                        set_error.set(None);
                        set_notice.set(Some(format!("exported {}", f.file_name)));
                    }
                    Err(e) => set_error.set(Some(e)),
                },
                Err(e) => fail(e),
            }
        };
        let share_link = {
            let id = id.clone();
            move |_| {
                let page = web_sys::window()
                    .and_then(|w| w.location().href().ok())
                    .unwrap_or_default();
                set_copied.set(None);
                match open_library().and_then(|l| l.share_link(&id, &page)) {
                    Ok(link) => set_share.set(Some((id.clone(), link))),
                    Err(e) => fail(e),
                }
            }
        };
        let name = e.name.clone();
        let n = e.name.clone();
        view! {
            <tr class="library-row" class:active=is_active.clone() data-id=id.clone() data-name=e.name.clone()>
                <td class="select">
                    <input type="radio" name="active-cal" title="Apply this calibration to the live data"
                        aria-label=format!("Apply \"{n}\" to the live data")
                        prop:checked=is_active.clone() on:click=select />
                </td>
                <td class="name" data-label="Name">
                    {move || if renaming.get() {
                        let n = name.clone();
                        view! {
                            <span class="rename-box">
                                <input class="rename" aria-label=format!("New name for \"{n}\"") prop:value=new_name
                                    on:input=move |ev| set_new_name.set(event_target_value(&ev))
                                    on:keydown={
                                        let save = save_name.clone();
                                        move |ev: web_sys::KeyboardEvent| match ev.key().as_str() {
                                            "Enter" => { ev.prevent_default(); save(()) }
                                            "Escape" => set_renaming.set(false),
                                            _ => {}
                                        }
                                    } />
                                <button class="small" aria-label=format!("Save the new name of \"{n}\"")
                                    on:click={ let save = save_name.clone(); move |_| save(()) }>"Save"</button>
                                <button class="small" aria-label=format!("Cancel renaming \"{n}\"")
                                    on:click=move |_| set_renaming.set(false)>"Cancel"</button>
                            </span>
                        }.into_any()
                    } else {
                        view! { <span>{name.clone()}</span> }.into_any()
                    }}
                </td>
                <td data-label="Date" class="date">{entry_date(&e)}</td>
                <td data-label="Board">{e.board.clone()}</td>
                <td data-label="Method">{e.method.clone()}</td>
                <td data-label="Sensors">{e.sensors.join(", ")}</td>
                <td class="quality" data-label="Quality">{
                    let lines = quality_lines(&e);
                    if lines.is_empty() {
                        view! { <span>"-"</span> }.into_any()
                    } else {
                        view! { <ul class="quality-list">{lines.into_iter().map(|l| view! { <li>{l}</li> }).collect_view()}</ul> }.into_any()
                    }
                }</td>
                <td class="actions">
                    <button class="small" aria-label=format!("Rename \"{n}\"") on:click=move |_| set_renaming.set(true)>"Rename"</button>
                    <button class="small export" aria-label=format!("Export \"{n}\" as a .json file") on:click=export>"Export .json"</button>
                    <button class="small" aria-label=format!("Share link for \"{n}\"") on:click=share_link>"Share link"</button>
                    <button class="small danger" aria-label=format!("Delete \"{n}\"") on:click=delete>"Delete"</button>
                </td>
            </tr>
        }
    };

    view! {
        <section class="screen library">
            <h2>"Library"</h2>
            <p class="hint">
                "Calibrations saved in this browser. The selected one is applied to the live data. "
                "Files use the documented calibration format (docs/calibration-format.md)."
            </p>
            <div class="toolbar">
                <label class="button">
                    "Import a calibration file (.json)"
                    <input id="library-import" type="file" accept=".json,application/json" on:change=on_import />
                </label>
            </div>
            {move || notice.get().map(|n| view! {
                <p class="notice" role="status">
                    {n}
                    {move || undo.get().map(|gone| {
                        let name = gone.entry.name.clone();
                        view! {
                            " "
                            <button id="library-undo" class="small" aria-label=format!("Undo deleting \"{name}\"")
                                on:click=move |_| match open_library().and_then(|mut l| l.restore(&gone)) {
                                    Ok(()) => changed(format!("\"{}\" is back in the library", gone.entry.name)),
                                    Err(e) => fail(e),
                                }>"Undo"</button>
                        }
                    })}
                </p>
            })}
            {move || error.get().map(|e| view! { <p class="error" role="alert">{e}</p> })}
            {move || share.get().map(|(id, link)| {
                let for_copy = link.clone();
                let copy = move |_| {
                    let text = for_copy.clone();
                    leptos::task::spawn_local(async move {
                        set_copied.set(Some(match copy_to_clipboard(&text).await {
                            Ok(()) => "copied".to_string(),
                            Err(e) => format!("not copied ({e}): select the link and copy it by hand"),
                        }));
                    });
                };
                view! {
                    <p class="share">
                        <label for="share-link">{format!("Share link for {id} (opening it imports the calibration): ")}</label>
                        <input id="share-link" class="share-link" readonly prop:value=link.clone() />
                        <button id="share-copy" class="small" on:click=copy>"Copy link"</button>
                        <span class="copied" role="status">{move || copied.get()}</span>
                    </p>
                }
            })}
            {move || match entries.get() {
                Err(e) => view! {
                    <div>
                        <p class="error" role="alert">{e}</p>
                        <button on:click=reset>"Reset library"</button>
                    </div>
                }.into_any(),
                Ok(list) if list.is_empty() => view! {
                    <p class="empty">"No calibration saved yet: run one on the Calibrate screen, or import a file."</p>
                }.into_any(),
                Ok(list) => view! {
                    <p class="library-none">
                        <label>
                            <input type="radio" name="active-cal" id="library-none"
                                prop:checked=move || state.active_id.get().is_none()
                                on:click=move |_| match open_library().and_then(|mut l| l.set_active(None)) {
                                    Ok(()) => changed("no calibration is applied: every screen shows raw data".into()),
                                    Err(e) => fail(e),
                                } />
                            " none (raw data)"
                        </label>
                        <span class="hint">" A selected calibration is applied by default only to data from the board it was made on."</span>
                    </p>
                    <table class="library-table">
                        <thead><tr>
                            <th>"Active"</th><th>"Name"</th><th>"Date"</th><th>"Board"</th><th>"Method"</th>
                            <th>"Sensors"</th><th>"Quality"</th><th></th>
                        </tr></thead>
                        <tbody>{list.into_iter().map(row).collect_view()}</tbody>
                    </table>
                }.into_any(),
            }}
        </section>
    }
}
