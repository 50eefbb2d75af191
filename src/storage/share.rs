//! Share links: a calibration file carried in the URL fragment as `#cal=<base64url>` (RFC 4648 URL-safe
//! alphabet, no padding). The fragment never reaches a server; opening the link imports the calibration.
//! The link knows nothing of the library (the library uses the link, not the other way round).

use base64::engine::general_purpose::URL_SAFE_NO_PAD;
use base64::Engine;
use imu_core::calibration::calibration_file::MAX_BYTES as MAX_FILE_BYTES;
use thiserror::Error;

/// Why a fragment carries no readable calibration (the library says it as `LibraryError::BadShareLink`).
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{0}")]
pub struct BadLink(pub String);

/// The fragment parameter that carries the calibration.
pub const PARAM: &str = "cal";

/// `page_url` without its fragment, plus `#cal=<base64url of the compacted calibration JSON>`.
pub fn link(page_url: &str, calibration_json: &str) -> String {
    let base = page_url.split('#').next().unwrap_or(page_url);
    // Compact the JSON (whitespace only) so the link is as short as the format allows.
    let compact = serde_json::from_str::<serde_json::Value>(calibration_json)
        .map(|v| v.to_string())
        .unwrap_or_else(|_| calibration_json.to_string());
    format!(
        "{base}#{PARAM}={}",
        URL_SAFE_NO_PAD.encode(compact.as_bytes())
    )
}

/// The calibration JSON in a fragment (`location.hash`, with or without '#', `&`-separated parameters).
/// `Ok(None)` when there is no `cal=` parameter.
pub fn calibration_from_fragment(fragment: &str) -> Result<Option<String>, BadLink> {
    let frag = fragment.strip_prefix('#').unwrap_or(fragment);
    let Some(value) = frag
        .split('&')
        .find_map(|kv| kv.strip_prefix(PARAM).and_then(|r| r.strip_prefix('=')))
    else {
        return Ok(None);
    };
    // base64 is 4/3 of the bytes: bound before decoding.
    if value.len() > MAX_FILE_BYTES * 4 / 3 + 4 {
        return Err(BadLink(format!(
            "it is {} characters long, too long for a calibration",
            value.len()
        )));
    }
    // Accept padded links too (some chat apps keep '=' as %3D).
    let value = value.replace("%3D", "").replace("%3d", "");
    let value = value.trim_end_matches('=');
    let bytes = URL_SAFE_NO_PAD
        .decode(value)
        .map_err(|e| BadLink(format!("not base64url: {e}")))?;
    let text =
        String::from_utf8(bytes).map_err(|_| BadLink("the decoded bytes are not text".into()))?;
    Ok(Some(text))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_replaces_fragment() {
        let json = "{\n  \"name\": \"desk board\",\n  \"x\": [1.5, -2]\n}";
        let url = link("http://127.0.0.1:8080/?a=1#library", json);
        assert!(url.starts_with("http://127.0.0.1:8080/?a=1#cal="), "{url}");
        // URL-safe alphabet, no padding: the only '=' are "a=1" and "cal=".
        assert!(!url[7..].contains('+') && !url[22..].contains('/'), "{url}");
        assert_eq!(url.matches('=').count(), 2, "{url}");
        let frag = &url[url.find('#').unwrap()..];
        let back = calibration_from_fragment(frag).unwrap().unwrap();
        assert_eq!(back, r#"{"name":"desk board","x":[1.5,-2]}"#);
        assert_eq!(calibration_from_fragment("#live").unwrap(), None);
        assert_eq!(calibration_from_fragment("").unwrap(), None);
    }

    #[test]
    fn garbage_is_a_bad_link() {
        let e = calibration_from_fragment("#cal=***").unwrap_err();
        assert!(e.0.starts_with("not base64url"), "{e}");
        let huge = format!("cal={}", "A".repeat(MAX_FILE_BYTES * 2));
        let e = calibration_from_fragment(&huge).unwrap_err();
        assert!(e.0.contains("too long"), "{e}");
    }
}
