//! Writing results to a file or to stdout.

use mcvar::Result;
use mcvar::io::output::{output_error, sweep_beside, write_file};
use std::io::Write;
use std::path::Path;

/// Writes `text` to `out` whole ([`emit_bytes`]).
pub fn emit(out: Option<&Path>, text: &str) -> Result<()> {
    emit_bytes(out, text.as_bytes())
}

/// Writes `text` (UTF-8, or NPY's bytes) to `out` whole (a temporary renamed into place, or a device
/// written in place: [`mcvar::io::output`]), or to stdout when `out` is None.
pub fn emit_bytes(out: Option<&Path>, text: &[u8]) -> Result<()> {
    match out {
        Some(path) => {
            // Leftover temporaries of killed runs go first (a short scan).
            sweep_beside(path);
            write_file(path, text)
        }
        None => {
            let mut stdout = std::io::stdout().lock();
            stdout
                .write_all(text)
                .and_then(|_| stdout.flush())
                .map_err(|e| output_error(Path::new("stdout"), e))
        }
    }
}

/// Pretty JSON with a trailing newline ([`mcvar::io::json::pretty`]).
pub fn json<T: serde::Serialize>(value: &T) -> String {
    mcvar::io::json::pretty(value)
}

/// Compact JSON on one line, for large arrays ([`mcvar::io::json::compact`]).
pub fn json_compact<T: serde::Serialize>(value: &T) -> String {
    mcvar::io::json::compact(value)
}
