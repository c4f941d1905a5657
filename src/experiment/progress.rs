//! Progress lines on stderr.

use std::time::Instant;

/// Writes `[  12.3 s] message` lines to stderr when enabled.
pub struct Progress {
    enabled: bool,
    start: Instant,
}

impl Progress {
    /// A progress reporter; silent unless `enabled`.
    pub fn new(enabled: bool) -> Self {
        Progress {
            enabled,
            start: Instant::now(),
        }
    }

    /// Prints one line.
    pub fn note(&self, message: &str) {
        if self.enabled {
            eprintln!("[{:7.1} s] {message}", self.start.elapsed().as_secs_f64());
        }
    }
}
