//! Resumable studies: every finished (domain, sampler, integrand, N) cell of
//! a recipe is kept on disk as it finishes, so an interrupted `reproduce`
//! restarts where it stopped.
//!
//! A cell's file is named by a hash of its key and has two lines. The
//! first, a JSON header, holds the cell format, the key in full (the mcvar
//! version, the cell format, the cell's (study label, N) and every recipe
//! field that changes a row: seed, trials, prediction mode and options,
//! spectrum realizations, seed, K and lmax) and the FNV-1a 64 checksum of
//! the second line, the row's JSON, byte for byte. A file whose key differs
//! is recomputed and overwritten; one that is damaged (a header that does
//! not parse, a wrong checksum: a digit edited inside valid JSON) too, and
//! that is said on stderr, naming the file. Rows are deterministic
//! functions of their key, so a resumed run ends with the same numbers as an
//! uninterrupted one (tests/it/resume.rs checks it), and JSON keeps every f64
//! exactly (shortest round-trip representation). Files are written whole
//! through [`crate::io::output`] (a temporary renamed into place, removed
//! on any failure); the temporaries of killed runs are swept on the first
//! write.

use crate::rng::fnv1a64;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The format of a cell file; changed whenever a row's content or the
/// file's layout changes. 2: the header line with the checksum; 3: the
/// sphere's truncation estimate by weighted block means and its degree
/// doubled where that estimate is not trusted (issue 17).
const CELL_FORMAT: u32 = 3;

/// A folder of finished cells.
#[derive(Debug, Clone)]
pub struct CellStore {
    dir: PathBuf,
    computed: Arc<AtomicUsize>,
    reused: Arc<AtomicUsize>,
    swept: Arc<AtomicBool>,
}

impl PartialEq for CellStore {
    fn eq(&self, other: &Self) -> bool {
        self.dir == other.dir
    }
}

impl CellStore {
    /// A store in `dir` (created on first write).
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        CellStore {
            dir: dir.into(),
            computed: Arc::new(AtomicUsize::new(0)),
            reused: Arc::new(AtomicUsize::new(0)),
            swept: Arc::new(AtomicBool::new(false)),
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
        if let Some(row) = self.read(&path, &key) {
            self.reused.fetch_add(1, Ordering::Relaxed);
            return Ok(row);
        }
        let row = make()?;
        self.computed.fetch_add(1, Ordering::Relaxed);
        let text = encode(&key, &row);
        // A cell that cannot be saved costs a recomputation on resume only;
        // the write leaves no temporary behind, whatever fails.
        if !self.swept.swap(true, Ordering::Relaxed) {
            crate::io::output::sweep_temps(&self.dir);
        }
        if std::fs::create_dir_all(&self.dir).is_ok() {
            let _ = crate::io::output::write_file(&path, text);
        }
        Ok(row)
    }

    /// The row in `path` when the file is `key`'s and whole. A file that is
    /// there but damaged (its header unreadable, its checksum wrong, its
    /// row not a row) is said on stderr, and recomputed by the caller.
    fn read<T: serde::de::DeserializeOwned>(&self, path: &Path, key: &str) -> Option<T> {
        let text = match std::fs::read(path) {
            Ok(t) => t,
            Err(_) => return None,
        };
        match decode(&text, key) {
            Ok(row) => row,
            Err(why) => {
                eprintln!(
                    "mcvar: warning: cell {} is damaged ({why}); recomputing it",
                    path.display()
                );
                None
            }
        }
    }
}

/// A cell file's first line.
#[derive(serde::Serialize, serde::Deserialize)]
struct Header {
    /// [`CELL_FORMAT`].
    cell_format: u32,
    /// The cell's key in full.
    key: String,
    /// FNV-1a 64 of the second line's bytes (the row's JSON), in hex.
    fnv1a64: String,
}

/// A cell file: the [`Header`] as JSON on the first line, the row's JSON
/// (whose exact bytes the header's checksum covers) on the second.
fn encode<T: serde::Serialize>(key: &str, row: &T) -> String {
    let row = serde_json::to_string(row).expect("cells serialize");
    let header = Header {
        cell_format: CELL_FORMAT,
        key: key.to_string(),
        fnv1a64: format!("{:016x}", fnv1a64(row.as_bytes())),
    };
    let mut text = serde_json::to_string(&header).expect("headers serialize");
    text.push('\n');
    text.push_str(&row);
    text.push('\n');
    text
}

/// The row of a cell file: `Ok(Some(row))` when it is `key`'s and whole,
/// `Ok(None)` when it is another key's (a hash collision: a miss, not
/// damage), `Err(why)` when it is damaged.
fn decode<T: serde::de::DeserializeOwned>(
    bytes: &[u8],
    key: &str,
) -> std::result::Result<Option<T>, String> {
    let text = std::str::from_utf8(bytes).map_err(|_| "not UTF-8 text".to_string())?;
    let (head, rest) = text
        .split_once('\n')
        .ok_or_else(|| "no header line".to_string())?;
    let header: Header =
        serde_json::from_str(head).map_err(|e| format!("unreadable header: {e}"))?;
    if header.cell_format != CELL_FORMAT || header.key != key {
        return Ok(None);
    }
    let row = rest
        .strip_suffix('\n')
        .ok_or_else(|| "truncated".to_string())?;
    let sum = format!("{:016x}", fnv1a64(row.as_bytes()));
    if sum != header.fnv1a64 {
        return Err(format!(
            "checksum {sum}, the header says {}",
            header.fnv1a64
        ));
    }
    serde_json::from_str(row)
        .map(Some)
        .map_err(|e| format!("unreadable row: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cell_file_round_trips_and_damage_is_detected() {
        let key = "mcvar test | white | N=16";
        let row = vec![0.125f64, 1.0 / 3.0, -2.5e-300];
        let text = encode(key, &row);
        assert_eq!(text.lines().count(), 2);
        assert_eq!(
            decode::<Vec<f64>>(text.as_bytes(), key),
            Ok(Some(row.clone()))
        );
        // Another key under the same name (a hash collision): a miss.
        assert_eq!(decode::<Vec<f64>>(text.as_bytes(), "other"), Ok(None));
        // A digit edited inside valid JSON: the checksum differs.
        let edited = text.replacen("0.125", "0.126", 1);
        let e = decode::<Vec<f64>>(edited.as_bytes(), key).unwrap_err();
        assert!(e.contains("checksum"), "{e}");
        // Truncated, or the header damaged.
        assert!(decode::<Vec<f64>>(&text.as_bytes()[..text.len() - 4], key).is_err());
        assert!(decode::<Vec<f64>>(&text.as_bytes()[3..], key).is_err());
        assert!(decode::<Vec<f64>>(b"", key).is_err());
    }

    #[test]
    fn a_damaged_cell_is_recomputed_and_repaired() {
        let dir = std::env::temp_dir().join(format!("mcvar-cells-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let store = CellStore::new(&dir);
        let make = || Ok(vec![1.5f64, 2.5]);
        assert_eq!(store.value("k", make).unwrap(), vec![1.5, 2.5]);
        let file = std::fs::read_dir(&dir)
            .unwrap()
            .next()
            .unwrap()
            .unwrap()
            .path();
        let good = std::fs::read_to_string(&file).unwrap();
        std::fs::write(&file, good.replacen("1.5", "1.7", 1)).unwrap();
        // Recomputed (not read back as 1.7), and the file rewritten whole.
        assert_eq!(store.value("k", make).unwrap(), vec![1.5, 2.5]);
        assert_eq!(store.counts(), (2, 0));
        assert_eq!(std::fs::read_to_string(&file).unwrap(), good);
        assert_eq!(store.value("k", make).unwrap(), vec![1.5, 2.5]);
        assert_eq!(store.counts(), (2, 1));
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            1,
            "no temporary left"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
