//! `cmd:TEMPLATE`: realizations made by a generator command.
//!
//! TEMPLATE is split into words with simple POSIX-style quoting ('…' keeps
//! everything, "…" keeps everything but `\"` and `\\`, a backslash outside
//! quotes keeps the next character) and run WITHOUT a shell, the first word
//! being the program. In each word the placeholders `{n}`, `{seed}`,
//! `{realization}`, `{realizations}`, `{dim}` and `{out}` are replaced (after
//! splitting, so a value never splits a word). The output is read from
//! standard output or, when the template has `{out}`, from that file (a path
//! in a private temporary folder that the sampler creates and removes), in
//! either point format (NPY when it starts with NPY's magic, else txt).
//!
//! With `{realization}` in the template the command runs once per
//! realization and prints that one realization. Otherwise it runs once per
//! (N, seed) with `{realizations}` = how many the study needs (told by
//! [`prepare`](super::Source::prepare)), its output spooled to a file and
//! read as a file sampler's.
//!
//! Every run has a time limit ([`set_timeout`]; `--cmd-timeout`, default
//! 600 s), after which the command is killed. A command that cannot start,
//! exits nonzero, is killed or prints points that fail the checks of
//! [`crate::io::point_files`] is an [`Error::Input`] naming the command (an
//! excerpt) and its exit status, with the last lines of its standard error.

use super::Source;
use crate::domain::PointSet;
use crate::error::{Error, Param, Result, excerpt};
use crate::io::point_files::{Geometry, PointFile};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The default time limit of one run, in seconds.
pub const DEFAULT_TIMEOUT_SECS: f64 = 600.0;

/// The time limit in milliseconds (process-wide: a setting of the run).
static TIMEOUT_MS: AtomicU64 = AtomicU64::new(600_000);

/// Sets the time limit of every command run, in seconds (> 0).
pub fn set_timeout(seconds: f64) -> Result<()> {
    if !(seconds > 0.0 && seconds <= 1e9) {
        return Err(Error::param(
            Param::Other("command timeout".into()),
            crate::params::num(seconds),
            "a number of seconds > 0",
        ));
    }
    TIMEOUT_MS.store((seconds * 1000.0).ceil() as u64, Ordering::Relaxed);
    Ok(())
}

fn timeout() -> Duration {
    Duration::from_millis(TIMEOUT_MS.load(Ordering::Relaxed))
}

/// The placeholders a template may contain.
pub const PLACEHOLDERS: &[&str] = &[
    "{n}",
    "{seed}",
    "{realization}",
    "{realizations}",
    "{dim}",
    "{out}",
];

/// Splits `template` into words by simple POSIX-style quoting (see the module doc).
pub fn split_words(template: &str) -> Result<Vec<String>> {
    let bad = |what: &str| {
        Error::param(
            Param::Sampler,
            excerpt(&format!("cmd:{template}")),
            format!("a command line ({what})"),
        )
    };
    let mut words = Vec::new();
    let mut word: Option<String> = None;
    let mut chars = template.chars();
    while let Some(c) = chars.next() {
        match c {
            c if c.is_whitespace() => words.extend(word.take()),
            '\'' => {
                let w = word.get_or_insert_with(String::new);
                loop {
                    match chars.next() {
                        Some('\'') => break,
                        Some(c) => w.push(c),
                        None => return Err(bad("a ' is not closed")),
                    }
                }
            }
            '"' => {
                let w = word.get_or_insert_with(String::new);
                loop {
                    match chars.next() {
                        Some('"') => break,
                        Some('\\') => match chars.next() {
                            Some(c @ ('"' | '\\')) => w.push(c),
                            Some(c) => {
                                w.push('\\');
                                w.push(c);
                            }
                            None => return Err(bad("a \" is not closed")),
                        },
                        Some(c) => w.push(c),
                        None => return Err(bad("a \" is not closed")),
                    }
                }
            }
            '\\' => match chars.next() {
                Some(c) => word.get_or_insert_with(String::new).push(c),
                None => return Err(bad("it ends in a backslash")),
            },
            c => word.get_or_insert_with(String::new).push(c),
        }
    }
    words.extend(word);
    if words.is_empty() {
        return Err(bad("no program given"));
    }
    Ok(words)
}

/// A private temporary folder, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new() -> Result<TempDir> {
        static COUNT: AtomicU64 = AtomicU64::new(0);
        let base = std::env::temp_dir();
        let mut last = None;
        for _ in 0..16 {
            let nanos = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.subsec_nanos());
            let dir = base.join(format!(
                "mcvar-cmd-{}-{}-{nanos}",
                std::process::id(),
                COUNT.fetch_add(1, Ordering::Relaxed)
            ));
            let mut b = std::fs::DirBuilder::new();
            #[cfg(unix)]
            std::os::unix::fs::DirBuilderExt::mode(&mut b, 0o700);
            match b.create(&dir) {
                Ok(()) => return Ok(TempDir(dir)),
                Err(e) => last = Some(e),
            }
        }
        Err(Error::Input {
            path: base.display().to_string(),
            message: format!(
                "cannot make a temporary folder for a command's output: {}",
                last.map_or_else(String::new, |e| e.to_string())
            ),
        })
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A generator command.
pub struct CommandSource {
    template: String,
    words: Vec<String>,
    per_realization: bool,
    uses_out: bool,
    geometry: Geometry,
    dir: TempDir,
    runs: AtomicU64,
    /// The realizations each N needs (the most asked by [`Source::prepare`]).
    wanted: Mutex<HashMap<usize, usize>>,
    /// Whole-N mode: the spooled output of each (N, seed).
    spools: Mutex<HashMap<(usize, u64), Arc<PointFile>>>,
}

impl CommandSource {
    /// The source of `template` (the text after `cmd:`).
    pub fn new(template: &str, geometry: Geometry) -> Result<CommandSource> {
        let words = split_words(template)?;
        Ok(CommandSource {
            template: template.to_string(),
            per_realization: words.iter().any(|w| w.contains("{realization}")),
            uses_out: words.iter().any(|w| w.contains("{out}")),
            words,
            geometry,
            dir: TempDir::new()?,
            runs: AtomicU64::new(0),
            wanted: Mutex::new(HashMap::new()),
            spools: Mutex::new(HashMap::new()),
        })
    }

    fn dim(&self) -> usize {
        match self.geometry {
            Geometry::Torus(d) => d,
            Geometry::Sphere { .. } => 3,
        }
    }

    /// Runs the command once and returns its output, scanned, and the path
    /// of the file holding it (the caller removes it).
    fn run(&self, n: usize, seed: u64, r: u64, count: usize) -> Result<(PointFile, PathBuf)> {
        let k = self.runs.fetch_add(1, Ordering::Relaxed);
        let out = self.dir.0.join(format!("out-{k}"));
        let stdout = self.dir.0.join(format!("stdout-{k}"));
        let stderr = self.dir.0.join(format!("stderr-{k}"));
        let value = |w: &str| {
            w.replace("{realizations}", &count.to_string())
                .replace("{realization}", &r.to_string())
                .replace("{n}", &n.to_string())
                .replace("{seed}", &seed.to_string())
                .replace("{dim}", &self.dim().to_string())
                .replace("{out}", &out.display().to_string())
        };
        let argv: Vec<String> = self.words.iter().map(|w| value(w)).collect();
        let line = argv.join(" ");
        let fail = |message: String| Error::Input {
            path: format!("the output of `{}`", excerpt(&line)),
            message,
        };
        let file = |p: &Path| {
            std::fs::File::create(p).map_err(|e| fail(format!("cannot make {}: {e}", p.display())))
        };
        let mut child = Command::new(&argv[0])
            .args(&argv[1..])
            .stdin(Stdio::null())
            .stdout(file(&stdout)?)
            .stderr(file(&stderr)?)
            .spawn()
            .map_err(|e| fail(format!("cannot run it: {e}")))?;
        let start = Instant::now();
        let limit = timeout();
        let mut pause = Duration::from_millis(1);
        let status = loop {
            match child.try_wait() {
                Ok(Some(status)) => break status,
                Ok(None) if start.elapsed() >= limit => {
                    let _ = child.kill();
                    let _ = child.wait();
                    return Err(fail(format!(
                        "it ran longer than the time limit of {} s and was killed (--cmd-timeout){}",
                        crate::params::num(limit.as_secs_f64()),
                        tail(&stderr)
                    )));
                }
                Ok(None) => {
                    std::thread::sleep(pause);
                    pause = (pause * 2).min(Duration::from_millis(20));
                }
                Err(e) => return Err(fail(format!("cannot wait for it: {e}"))),
            }
        };
        if !status.success() {
            return Err(fail(format!("it failed ({status}){}", tail(&stderr))));
        }
        let _ = std::fs::remove_file(&stderr);
        let path = if self.uses_out {
            let _ = std::fs::remove_file(&stdout);
            out
        } else {
            stdout
        };
        let scanned = PointFile::scan(&path, self.geometry).map_err(|e| match e {
            Error::Input { message, .. } => fail(message),
            other => other,
        });
        match scanned {
            Ok(f) if f.n != n => {
                let _ = std::fs::remove_file(&path);
                Err(fail(format!(
                    "it printed sets of {} points, not N = {n}",
                    f.n
                )))
            }
            Ok(f) => Ok((f, path)),
            Err(e) => {
                let _ = std::fs::remove_file(&path);
                Err(e)
            }
        }
    }
}

/// The last lines of a command's standard error (at most 3 lines and 300
/// characters), as `; stderr: …`, or nothing when it wrote none.
fn tail(path: &Path) -> String {
    use std::io::{Read, Seek, SeekFrom};
    let Ok(mut f) = std::fs::File::open(path) else {
        return String::new();
    };
    let len = f.metadata().map_or(0, |m| m.len());
    let _ = f.seek(SeekFrom::Start(len.saturating_sub(4096)));
    let mut bytes = Vec::new();
    let _ = f.take(4096).read_to_end(&mut bytes);
    let text = String::from_utf8_lossy(&bytes);
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    if lines.is_empty() {
        return String::new();
    }
    let last = lines[lines.len().saturating_sub(3)..].join(" | ");
    format!(
        "; stderr: {}",
        crate::error::excerpt_to(&last, crate::error::VALUE_CHARS * 4)
    )
}

impl Source for CommandSource {
    fn spec(&self) -> String {
        format!("cmd:{}", self.template)
    }
    fn name(&self) -> &'static str {
        "cmd"
    }
    fn check_n(&self, _n: usize) -> Result<()> {
        Ok(())
    }
    fn get(&self, n: usize, seed: u64, r: u64) -> Result<PointSet> {
        let wanted = self
            .wanted
            .lock()
            .expect("command lock")
            .get(&n)
            .copied()
            .unwrap_or(0);
        let count = wanted.max(usize::try_from(r).unwrap_or(usize::MAX).saturating_add(1));
        if self.per_realization {
            let (f, path) = self.run(n, seed, r, count)?;
            let set = if f.realizations == 1 {
                f.read(0)
            } else {
                Err(Error::Input {
                    path: f.name().to_string(),
                    message: format!(
                        "the command printed {} realizations; with {{realization}} it prints one",
                        f.realizations
                    ),
                })
            };
            let _ = std::fs::remove_file(&path);
            return set;
        }
        let file = {
            let mut spools = self.spools.lock().expect("command lock");
            match spools.get(&(n, seed)) {
                Some(f) if f.realizations >= count => f.clone(),
                _ => {
                    let (f, path) = self.run(n, seed, r, count)?;
                    if f.realizations < count {
                        let _ = std::fs::remove_file(&path);
                        return Err(Error::Input {
                            path: format!("the output of `{}`", excerpt(&self.template)),
                            message: format!(
                                "it printed {} realizations; {{realizations}} = {count} were asked for",
                                f.realizations
                            ),
                        });
                    }
                    let f = Arc::new(f);
                    spools.insert((n, seed), f.clone());
                    f
                }
            }
        };
        file.read(usize::try_from(r).unwrap_or(usize::MAX))
            .map_err(|e| match e {
                Error::Input { message, .. } => Error::Input {
                    path: format!("the output of `{}`", excerpt(&self.template)),
                    message,
                },
                other => other,
            })
    }
    fn realizations(&self, _n: usize) -> Option<usize> {
        None
    }
    fn external(&self) -> String {
        format!("command {}", self.template)
    }
    fn content_digest(&self, _n: usize) -> Result<Option<u64>> {
        Ok(None)
    }
    fn prepare(&self, n: usize, _seed: u64, count: usize) -> Result<()> {
        let mut wanted = self.wanted.lock().expect("command lock");
        let w = wanted.entry(n).or_insert(0);
        *w = (*w).max(count);
        Ok(())
    }
    fn fixed_n(&self) -> Option<usize> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_split_as_a_posix_shell_splits_them() {
        let w = split_words(r#"sh -c 'echo a  b' "x \"y\" \z" p\ q {n}"#).unwrap();
        assert_eq!(
            w,
            vec!["sh", "-c", "echo a  b", r#"x "y" \z"#, "p q", "{n}"]
        );
        assert_eq!(split_words("a '' b").unwrap(), vec!["a", "", "b"]);
        assert!(split_words("a 'b").is_err());
        assert!(split_words("a \"b").is_err());
        assert!(split_words("a \\").is_err());
        assert!(split_words("   ").is_err());
    }
}
