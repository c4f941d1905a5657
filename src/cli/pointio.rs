//! The txt point format shared with utk and psa: one point per line,
//! coordinates separated by spaces, a line `#` between realizations.
//! Reading also accepts blank lines and `#` comment lines (any line starting
//! with `#` ends the current realization). Torus coordinates are taken modulo 1;
//! sphere points must be unit vectors (x y z).

use mcvar::domain::PointSet;
use mcvar::domain::torus::wrap;
use mcvar::{Error, Result};
use std::io::Write;
use std::path::Path;

/// Writes one realization in the txt format (shortest round-trip decimals),
/// after a `#` line unless it is the `first`: realizations can be written
/// as they are drawn, none kept.
pub fn write_txt_set(out: &mut dyn Write, set: &PointSet, first: bool) -> std::io::Result<()> {
    if !first {
        out.write_all(b"#\n")?;
    }
    for p in set.points() {
        for (k, x) in p.iter().enumerate() {
            if k > 0 {
                out.write_all(b" ")?;
            }
            write!(out, "{x}")?;
        }
        out.write_all(b"\n")?;
    }
    Ok(())
}

/// Reads realizations from a txt file; all must have the same dimension and N.
/// `torus`: coordinates are reduced modulo 1.
pub fn read_txt(path: &Path, torus: bool) -> Result<Vec<PointSet>> {
    let name = path.display().to_string();
    let bad = |message: String| Error::Input {
        path: name.clone(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
    let mut sets: Vec<PointSet> = Vec::new();
    let mut current: Option<PointSet> = None;
    let mut dim = None;
    for (lineno, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with('#') {
            sets.extend(current.take());
            continue;
        }
        let coords: Vec<f64> = line
            .split_whitespace()
            .map(|t| t.parse::<f64>().ok().filter(|x| x.is_finite()))
            .collect::<Option<_>>()
            .ok_or_else(|| {
                bad(format!(
                    "line {}: `{line}` is not a list of finite numbers",
                    lineno + 1
                ))
            })?;
        let d = *dim.get_or_insert(coords.len());
        if coords.len() != d {
            return Err(bad(format!(
                "line {}: {} coordinates, but earlier points have {d}",
                lineno + 1,
                coords.len()
            )));
        }
        let set = current.get_or_insert_with(|| PointSet::with_capacity(d, 0));
        set.coords
            .extend(coords.into_iter().map(|x| if torus { wrap(x) } else { x }));
    }
    sets.extend(current.take());
    let Some(first) = sets.first() else {
        return Err(bad("no points".into()));
    };
    let n = first.len();
    if let Some((i, s)) = sets.iter().enumerate().find(|(_, s)| s.len() != n) {
        return Err(bad(format!(
            "realization {} has {} points, the first has {n}",
            i + 1,
            s.len()
        )));
    }
    Ok(sets)
}
