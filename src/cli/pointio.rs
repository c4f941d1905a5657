//! Writing the txt point format shared with utk and psa: one point per line,
//! coordinates separated by spaces, a line `#` between realizations. The
//! library reads it (src/io/points.rs).

use mcvar::domain::PointSet;
use std::io::Write;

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
