//! Writing the txt point format shared with utk and psa: one point per line,
//! coordinates separated by spaces, a line `#` between realizations. The
//! library reads it (src/io/points.rs).

use mcvar::domain::PointSet;
use std::fmt::Write as _;

/// Formats realizations in the txt format (shortest round-trip decimals).
pub fn write_txt(sets: &[PointSet]) -> String {
    let mut out = String::new();
    for (i, set) in sets.iter().enumerate() {
        if i > 0 {
            out.push_str("#\n");
        }
        for p in set.points() {
            let line: Vec<String> = p.iter().map(|x| format!("{x}")).collect();
            let _ = writeln!(out, "{}", line.join(" "));
        }
    }
    out
}
