//! The resource budget: how much memory a run may take, and how much work it
//! may start.
//!
//! Every command estimates its peak memory from its parameters before it
//! allocates (the terms of each estimate are commented where it is made) and
//! refuses an estimate above the budget with an [`Error::InvalidParameter`]
//! naming the parameter, the estimate and the budget.
//!
//! The memory budget, in bytes, is process-wide ([`set`], [`current`]): by
//! default half of the machine's physical memory (`MemTotal` of
//! /proc/meminfo), or [`FALLBACK_BYTES`] (4 GiB) where that cannot be read;
//! the environment variable `MCVAR_MAX_MEMORY` overrides it, and the CLI's
//! `--max-memory` overrides both. Sizes are written as [`parse_size`] reads
//! them: bytes, or a number with a unit K, M, G or T, powers of 1024 (KiB …
//! TiB and KB … TB are read as the same binary units), e.g. `512M`, `1.5G`.
//!
//! Work is capped, not budgeted: a run whose count of elementary evaluations
//! (a point times a frequency, a sample point drawn and evaluated, a ray) is
//! above [`MAX_WORK`] = 10^16 is refused up front with its estimate. At an
//! optimistic 10^10 evaluations a second (several times this crate's fastest
//! kernel on two cores) that is 10^6 s, 11.6 days: no sane run reaches it,
//! and 2^64 − 1 trials or realizations are refused instead of started.
//!
//! Estimates are computed in f64, so they never overflow; a NaN estimate is
//! refused like a too-large one.

use crate::error::{Error, Param, Result};
use std::fmt;
use std::sync::Mutex;

/// The environment variable that sets the memory budget.
pub const ENV: &str = "MCVAR_MAX_MEMORY";

/// The budget where the machine's memory cannot be read (not Linux): 4 GiB.
pub const FALLBACK_BYTES: u64 = 4 << 30;

/// The largest size [`parse_size`] accepts: 2^62 bytes (4 EiB).
pub const MAX_SIZE: u64 = 1 << 62;

/// The most elementary evaluations a run may start (see the module doc).
pub const MAX_WORK: f64 = 1e16;

/// The optimistic rate behind [`MAX_WORK`], evaluations per second.
pub const OPTIMISTIC_RATE: f64 = 1e10;

/// Where the budget came from, for its messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Half of the machine's physical memory of `total` bytes.
    Machine {
        /// MemTotal, bytes.
        total: u64,
    },
    /// [`FALLBACK_BYTES`]: the machine's memory is unknown.
    Fallback,
    /// The environment variable [`ENV`].
    Env,
    /// The CLI's `--max-memory`.
    Flag,
}

/// A memory budget.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    /// The most bytes a run may take.
    pub bytes: u64,
    /// Where the value came from.
    pub source: Source,
}

impl fmt::Display for Budget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let b = human_bytes(self.bytes as f64);
        match self.source {
            Source::Machine { total } => write!(
                f,
                "{b} (half of this machine's {} of memory)",
                human_bytes(total as f64)
            ),
            Source::Fallback => {
                write!(f, "{b} (the default where the machine's memory is unknown)")
            }
            Source::Env => write!(f, "{b} (set by {ENV})"),
            Source::Flag => write!(f, "{b} (set by --max-memory)"),
        }
    }
}

static BUDGET: Mutex<Option<Budget>> = Mutex::new(None);

/// Installs `budget` for the rest of the process.
pub fn set(budget: Budget) {
    *BUDGET.lock().unwrap_or_else(|e| e.into_inner()) = Some(budget);
}

/// The budget in force: the one [`set`], else the one the environment gives
/// ([`from_env`]; an unreadable value is ignored here, the CLI reports it),
/// else [`machine_default`].
pub fn current() -> Budget {
    let mut b = BUDGET.lock().unwrap_or_else(|e| e.into_inner());
    *b.get_or_insert_with(|| from_env().ok().flatten().unwrap_or_else(machine_default))
}

/// Half of MemTotal from /proc/meminfo, or [`FALLBACK_BYTES`].
pub fn machine_default() -> Budget {
    match std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| mem_total(&t))
    {
        Some(total) => Budget {
            bytes: total / 2,
            source: Source::Machine { total },
        },
        None => Budget {
            bytes: FALLBACK_BYTES,
            source: Source::Fallback,
        },
    }
}

/// MemTotal in bytes from the text of /proc/meminfo (`MemTotal: 24683536 kB`).
pub fn mem_total(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemTotal:"))?;
    let mut parts = line["MemTotal:".len()..].split_whitespace();
    let value: u64 = parts.next()?.parse().ok()?;
    let unit = match parts.next() {
        Some("kB") => 1024,
        None => 1,
        Some(_) => return None,
    };
    value.checked_mul(unit).filter(|&b| b > 0)
}

/// The budget `MCVAR_MAX_MEMORY` sets, None when unset; a bad value is an
/// error naming the variable.
pub fn from_env() -> Result<Option<Budget>> {
    match std::env::var(ENV) {
        Err(std::env::VarError::NotPresent) => Ok(None),
        Err(std::env::VarError::NotUnicode(v)) => Err(Error::param(
            Param::Other(ENV.to_string()),
            v.to_string_lossy(),
            SIZE_ALLOWED,
        )),
        Ok(text) => parse_size(&text)
            .map(|bytes| {
                Some(Budget {
                    bytes,
                    source: Source::Env,
                })
            })
            .map_err(|allowed| {
                Error::param(
                    Param::Other(ENV.to_string()),
                    crate::error::excerpt(&text),
                    allowed,
                )
            }),
    }
}

/// What [`parse_size`] accepts, for error messages.
pub const SIZE_ALLOWED: &str = "a memory size: a positive number of bytes, or a number with a unit \
     K, M, G or T (powers of 1024; KiB..TiB and KB..TB mean the same), e.g. 512M or 1.5G";

/// Reads a memory size: a number (decimal, optionally with a fraction or an
/// exponent) and an optional unit, case-insensitive: none or B (bytes), K,
/// M, G, T (2^10, 2^20, 2^30, 2^40 bytes), each also written KiB … TiB or
/// KB … TB with the same binary meaning. The size is rounded down to whole
/// bytes and must be from 1 byte to [`MAX_SIZE`]. The error is what is
/// allowed.
pub fn parse_size(text: &str) -> std::result::Result<u64, String> {
    let t = text.trim();
    let split = t
        .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
        .unwrap_or(t.len());
    let (number, unit) = (t[..split].trim(), t[split..].trim());
    let scale: u64 = match unit.to_ascii_lowercase().as_str() {
        "" | "b" => 1,
        "k" | "kb" | "kib" => 1 << 10,
        "m" | "mb" | "mib" => 1 << 20,
        "g" | "gb" | "gib" => 1 << 30,
        "t" | "tb" | "tib" => 1 << 40,
        _ => return Err(SIZE_ALLOWED.to_string()),
    };
    let ok_chars = !number.is_empty()
        && number
            .chars()
            .all(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '+' | '-'));
    let value: f64 = match number.parse() {
        Ok(v) if ok_chars => v,
        _ => return Err(SIZE_ALLOWED.to_string()),
    };
    let bytes = value * scale as f64;
    if bytes.is_nan() || bytes < 1.0 {
        return Err(format!("{SIZE_ALLOWED}; at least 1 byte"));
    }
    if bytes > MAX_SIZE as f64 {
        return Err(format!("{SIZE_ALLOWED}; at most 4 EiB (2^62 bytes)"));
    }
    Ok(bytes.floor() as u64)
}

/// `bytes` in binary units with one decimal: `512 bytes`, `1.5 KiB`, `74.5 GiB`;
/// beyond 1024 EiB in scientific notation (`3.0e30 bytes`).
pub fn human_bytes(bytes: f64) -> String {
    if !bytes.is_finite() || bytes >= 1024f64.powi(7) {
        return format!("{bytes:.1e} bytes");
    }
    if bytes < 1024.0 {
        return format!("{} bytes", bytes.max(0.0).round());
    }
    let units = ["KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = bytes / 1024.0;
    let mut i = 0;
    while v >= 1024.0 && i + 1 < units.len() {
        v /= 1024.0;
        i += 1;
    }
    format!("{v:.1} {}", units[i])
}

/// Refuses `bytes` (an estimate of what `what` needs) above the budget in
/// force, as an error on `param` = `value`.
pub fn check_memory(param: Param, value: impl fmt::Display, bytes: f64, what: &str) -> Result<()> {
    check_memory_within(current(), param, value, bytes, what)
}

/// [`check_memory`] against a given budget.
pub fn check_memory_within(
    budget: Budget,
    param: Param,
    value: impl fmt::Display,
    bytes: f64,
    what: &str,
) -> Result<()> {
    if bytes <= budget.bytes as f64 {
        return Ok(());
    }
    Err(Error::param(
        param,
        value,
        format!(
            "{what} needs about {} of memory, over the memory budget of {budget}; \
             lower it, or raise the budget with --max-memory SIZE or {ENV}=SIZE",
            human_bytes(bytes)
        ),
    ))
}

/// Refuses work above [`MAX_WORK`]: `evaluations` (an estimate of the
/// elementary evaluations `what` takes) as an error on `param` = `value`.
pub fn check_work(
    param: Param,
    value: impl fmt::Display,
    evaluations: f64,
    what: &str,
) -> Result<()> {
    if evaluations <= MAX_WORK {
        return Ok(());
    }
    Err(Error::param(
        param,
        value,
        format!(
            "{what} takes about {evaluations:.1e} evaluations, over mcvar's cap of {MAX_WORK:.0e} \
             (11.6 days at an optimistic {OPTIMISTIC_RATE:.0e} a second); lower it"
        ),
    ))
}

/// Bytes of `count` values of type T, in f64.
pub fn bytes_of<T>(count: f64) -> f64 {
    count * std::mem::size_of::<T>() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_as_hand_computed() {
        // Oracle: the values by hand, 1K = 1024, 1M = 1048576, 1G = 1073741824,
        // 1T = 1099511627776.
        let cases: &[(&str, u64)] = &[
            ("1", 1),
            ("4096", 4096),
            ("10b", 10),
            ("1K", 1024),
            ("2k", 2048),
            ("1KiB", 1024),
            ("1KB", 1024),
            ("512M", 536_870_912),
            ("512MiB", 536_870_912),
            ("1.5G", 1_610_612_736),
            ("1.5 GB", 1_610_612_736),
            ("2g", 2_147_483_648),
            ("1T", 1_099_511_627_776),
            ("0.5tib", 549_755_813_888),
            ("1e3", 1000),
            ("1.5e3K", 1_536_000),
            ("  64M ", 67_108_864),
            ("1.9", 1),
        ];
        for &(text, bytes) in cases {
            assert_eq!(parse_size(text), Ok(bytes), "{text}");
        }
    }

    #[test]
    fn bad_sizes_are_refused() {
        for text in [
            "", "0", "0M", "-1", "-5M", "0.4", "NaN", "nan", "inf", "infinity", "1e400", "abc",
            "12X", "1.5.5G", "G", "1 2M", "1e30T", "5000000T", "0x10", "1MM", "--1",
        ] {
            assert!(parse_size(text).is_err(), "{text:?} accepted");
        }
        assert_eq!(parse_size("4194304T"), Ok(MAX_SIZE));
        assert!(parse_size("4194305T").is_err());
    }

    #[test]
    fn mem_total_reads_meminfo() {
        let text = "MemTotal:       24683536 kB\nMemFree:         4386272 kB\n";
        assert_eq!(mem_total(text), Some(24_683_536 * 1024));
        assert_eq!(mem_total("MemFree: 1 kB\n"), None);
        assert_eq!(mem_total("MemTotal: x kB\n"), None);
    }

    #[test]
    fn human_units_are_binary() {
        assert_eq!(human_bytes(512.0), "512 bytes");
        assert_eq!(human_bytes(1536.0), "1.5 KiB");
        // 8e10 bytes = 8e10 / 2^30 GiB = 74.505... GiB.
        assert_eq!(human_bytes(8e10), "74.5 GiB");
        assert_eq!(human_bytes(3e30), "3.0e30 bytes");
        assert_eq!(human_bytes(f64::INFINITY), "inf bytes");
    }

    #[test]
    fn estimates_above_the_budget_are_refused_naming_both() {
        let b = Budget {
            bytes: 1 << 20,
            source: Source::Flag,
        };
        assert!(check_memory_within(b, Param::N, 1, (1 << 20) as f64, "x").is_ok());
        let e = check_memory_within(b, Param::N, 7, 2.0 * (1 << 20) as f64, "the grid")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("invalid N = 7: the grid needs about 2.0 MiB"),
            "{e}"
        );
        assert!(e.contains("budget of 1.0 MiB (set by --max-memory)"), "{e}");
        assert!(check_memory_within(b, Param::N, 1, f64::NAN, "x").is_err());
        assert!(check_memory_within(b, Param::N, 1, f64::INFINITY, "x").is_err());
    }

    #[test]
    fn work_above_the_cap_is_refused() {
        assert!(check_work(Param::Trials, 1, MAX_WORK, "x").is_ok());
        let e = check_work(Param::Trials, 9, 3.0e20, "the trials")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("invalid trials = 9: the trials takes about 3.0e20"),
            "{e}"
        );
        assert!(check_work(Param::Trials, 1, f64::NAN, "x").is_err());
    }
}
