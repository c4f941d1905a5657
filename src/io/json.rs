//! The JSON texts mcvar writes: serde_json's pretty form (`mcvar variance
//! --format json`, `mcvar list --format json`) and its compact one-line form
//! (`mcvar spectrum --format json`), each with a trailing newline. In the
//! library so that the CLI and the Python package (python/, `Variance.to_json`)
//! write the same bytes.

/// Pretty JSON with a trailing newline.
pub fn pretty<T: serde::Serialize + ?Sized>(value: &T) -> String {
    let mut s = serde_json::to_string_pretty(value).expect("mcvar's types serialize");
    s.push('\n');
    s
}

/// Compact JSON on one line, for large arrays, with a trailing newline.
pub fn compact<T: serde::Serialize + ?Sized>(value: &T) -> String {
    let mut s = serde_json::to_string(value).expect("mcvar's types serialize");
    s.push('\n');
    s
}
