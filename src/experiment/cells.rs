//! Resumable studies: every finished (domain, sampler, integrand, N) cell of
//! a recipe is kept on disk as it finishes, so an interrupted `reproduce`
//! restarts where it stopped.
//!
//! A cell's file is named by a hash of its key and holds the key in full:
//! the mcvar version, the cell format, the cell's (study label, N) and every
//! recipe field that changes a row (seed, trials, prediction mode and
//! options, spectrum realizations, seed, K and lmax). A file whose key
//! differs, or that does not parse, is recomputed and overwritten. Rows are
//! deterministic functions of their key, so a resumed run ends with the same
//! numbers as an uninterrupted one (tests/resume.rs checks it), and JSON
//! keeps every f64 exactly (shortest round-trip representation). Files are
//! written under a temporary name and renamed.

use crate::rng::fnv1a64;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The format of a cell file; changed whenever a row's content changes.
const CELL_FORMAT: u32 = 1;

/// A folder of finished cells.
#[derive(Debug, Clone)]
pub struct CellStore {
    dir: PathBuf,
    computed: Arc<AtomicUsize>,
    reused: Arc<AtomicUsize>,
}

impl PartialEq for CellStore {
    fn eq(&self, other: &Self) -> bool {
        self.dir == other.dir
    }
}

#[derive(serde::Serialize, serde::Deserialize)]
struct CellFile<T> {
    key: String,
    row: T,
}

impl CellStore {
    /// A store in `dir` (created on first write).
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        CellStore {
            dir: dir.into(),
            computed: Arc::new(AtomicUsize::new(0)),
            reused: Arc::new(AtomicUsize::new(0)),
        }
    }

    /// (cells computed, cells read back) since the store was made.
    pub fn counts(&self) -> (usize, usize) {
        (
            self.computed.load(Ordering::Relaxed),
            self.reused.load(Ordering::Relaxed),
        )
    }

    fn path(&self, key: &str) -> PathBuf {
        self.dir
            .join(format!("{:016x}.json", fnv1a64(key.as_bytes())))
    }

    /// Any deterministic value under a caller-made `key` (which must name
    /// every parameter the value depends on; the mcvar version and the cell
    /// format are added here), from disk when it is there, else from `make`
    /// (and then saved). A study's rows use it under [`super::Recipe::cell_key`],
    /// the Cornell box's MSE rows under their own.
    pub fn value<T: serde::Serialize + serde::de::DeserializeOwned + Clone>(
        &self,
        key: &str,
        make: impl FnOnce() -> crate::Result<T>,
    ) -> crate::Result<T> {
        let key = if key.starts_with("mcvar ") {
            key.to_string()
        } else {
            format!(
                "mcvar {} cell-format {CELL_FORMAT} | {key}",
                env!("CARGO_PKG_VERSION")
            )
        };
        let path = self.path(&key);
        if let Ok(text) = std::fs::read_to_string(&path) {
            if let Ok(cell) = serde_json::from_str::<CellFile<T>>(&text) {
                if cell.key == key {
                    self.reused.fetch_add(1, Ordering::Relaxed);
                    return Ok(cell.row);
                }
            }
        }
        let row = make()?;
        self.computed.fetch_add(1, Ordering::Relaxed);
        let text = serde_json::to_string(&CellFile {
            key,
            row: row.clone(),
        })
        .expect("cells serialize");
        let tmp = path.with_extension(format!("tmp{}", std::process::id()));
        // A cell that cannot be saved costs a recomputation on resume only.
        if std::fs::create_dir_all(&self.dir).is_ok() && std::fs::write(&tmp, text).is_ok() {
            let _ = std::fs::rename(&tmp, &path);
        }
        Ok(row)
    }
}
