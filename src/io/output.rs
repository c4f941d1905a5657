//! Checked outputs: every file mcvar writes goes through [`OutputFile`] (or
//! [`write_file`]), so that a failure is always reported and nothing is ever
//! left half-written (issue 13).
//!
//! A regular file (or a path that does not exist yet) is written to a
//! temporary file next to it, `.NAME.mcvar-tmpPID-SEQ`, and renamed into
//! place by [`OutputFile::commit`]: a reader sees the old file or the whole
//! new one, never a part (rename(2) is atomic within a file system). The
//! temporary is created at once, so an unwritable folder fails before any
//! slow work, and it is removed on every error path and when the
//! [`OutputFile`] is dropped without a commit. A target that exists and is
//! not a regular file (`/dev/full`, `/dev/stdout`, a FIFO) is written in
//! place, every error checked: a device is never renamed over. Every failure
//! (create, write, flush, sync, rename) is an [`Error::Output`] naming the
//! target and the OS error (the CLI's exit code 1).
//!
//! A process killed between create and rename leaves its temporary behind;
//! [`sweep_temps`] removes those of processes that are gone (the PID in the
//! name is looked up in /proc on Linux; elsewhere, temporaries older than a
//! day are removed). The runs that write into a folder and the disk caches
//! call it.
//!
//! [`DirLock`] is the advisory lock (std's `File::lock`, flock(2) on Linux)
//! a run takes on its output folder, so two runs on one folder take turns.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{self, BufWriter, Read as _, Seek as _, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime};

/// The marker of a temporary's name: `.NAME.mcvar-tmpPID-SEQ`.
const TMP_MARK: &str = ".mcvar-tmp";

/// Temporaries older than this are swept where the PID cannot be checked.
const STALE_AGE: Duration = Duration::from_secs(24 * 3600);

/// Distinguishes the temporaries of one process's threads.
static SEQ: AtomicU64 = AtomicU64::new(0);

/// What an [`OutputFile`] writes into: a file, or (in unit tests) a writer
/// that fails on purpose.
trait Sink: Write + Send {
    /// Makes the written bytes durable (fsync for a file).
    fn sync(&mut self) -> io::Result<()>;
}

impl Sink for File {
    fn sync(&mut self) -> io::Result<()> {
        self.sync_all()
    }
}

/// A file being written: see the module docs. Implements [`Write`]; map its
/// I/O errors with [`OutputFile::error`], and call [`OutputFile::commit`]
/// at the end.
pub struct OutputFile {
    target: PathBuf,
    /// The temporary, None when the target is written in place.
    tmp: Option<PathBuf>,
    out: Option<BufWriter<Box<dyn Sink>>>,
}

impl std::fmt::Debug for OutputFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OutputFile")
            .field("target", &self.target)
            .field("tmp", &self.tmp)
            .finish()
    }
}

/// [`Error::Output`] for `path`.
pub fn output_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The temporary next to `target` for this process.
fn temp_path(target: &Path) -> PathBuf {
    let name = target
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let seq = SEQ.fetch_add(1, Ordering::Relaxed);
    target.with_file_name(format!(".{name}{TMP_MARK}{}-{seq}", std::process::id()))
}

impl OutputFile {
    /// Starts writing `path`: creates its temporary now (or opens a device
    /// in place), so that a missing, read-only or non-directory folder is an
    /// error before any work is done.
    pub fn create(path: impl AsRef<Path>) -> Result<OutputFile> {
        let given = path.as_ref();
        // Through a symbolic link, the file it names is replaced, not the link.
        let target = match std::fs::symlink_metadata(given) {
            Ok(m) if m.file_type().is_symlink() => {
                std::fs::canonicalize(given).unwrap_or_else(|_| given.to_path_buf())
            }
            _ => given.to_path_buf(),
        };
        let meta = std::fs::metadata(&target);
        if meta.as_ref().is_ok_and(|m| m.is_dir()) {
            return Err(output_error(given, "is a directory"));
        }
        // /dev/stdout, /dev/fd/N, /proc/self/fd/N name an open file of
        // this process (perhaps the shell's `> file`): written in place too.
        let special = [given, target.as_path()]
            .iter()
            .any(|p| p.starts_with("/dev") || p.starts_with("/proc"));
        let regular = meta.as_ref().is_ok_and(|m| m.is_file());
        if meta.is_ok() && (!regular || special) {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .truncate(regular)
                .open(given)
                .map_err(|e| output_error(given, e))?;
            return Ok(OutputFile {
                target: given.to_path_buf(),
                tmp: None,
                out: Some(BufWriter::new(Box::new(file))),
            });
        }
        let tmp = temp_path(&target);
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(|e| output_error(given, e))?;
        Ok(OutputFile {
            target,
            tmp: Some(tmp),
            out: Some(BufWriter::new(Box::new(file))),
        })
    }

    /// A file whose temporary is written through `sink` (unit tests inject
    /// failures with it); the temporary is created empty at once.
    #[cfg(test)]
    fn with_sink(target: &Path, sink: Box<dyn Sink>) -> Result<OutputFile> {
        let tmp = temp_path(target);
        File::create(&tmp).map_err(|e| output_error(target, e))?;
        Ok(OutputFile {
            target: target.to_path_buf(),
            tmp: Some(tmp),
            out: Some(BufWriter::new(sink)),
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.target
    }

    /// The temporary being written, None for a target written in place.
    pub fn temp(&self) -> Option<&Path> {
        self.tmp.as_deref()
    }

    /// `e` as this file's [`Error::Output`].
    pub fn error(&self, e: impl std::fmt::Display) -> Error {
        output_error(&self.target, e)
    }

    /// Writes all of `bytes`, or fails with this file's [`Error::Output`].
    pub fn write_bytes(&mut self, bytes: &[u8]) -> Result<()> {
        self.write_all(bytes).map_err(|e| self.error(e))
    }

    /// Flushes, syncs and renames the temporary into place (flushes a
    /// device): the file is complete. On failure the temporary is removed.
    pub fn commit(mut self) -> Result<()> {
        let out = self.out.take().expect("an OutputFile is committed once");
        let mut sink = out.into_inner().map_err(|e| self.error(e.error()))?;
        let Some(tmp) = self.tmp.clone() else {
            // A device or a FIFO: there is nothing to sync or rename.
            return sink.flush().map_err(|e| self.error(e));
        };
        sink.flush()
            .and_then(|_| sink.sync())
            .map_err(|e| self.error(e))?;
        drop(sink);
        std::fs::rename(&tmp, &self.target).map_err(|e| self.error(e))?;
        self.tmp = None;
        Ok(())
    }
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.out.as_mut().expect("not committed").write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.out.as_mut().expect("not committed").write_all(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.out.as_mut().expect("not committed").flush()
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        // Not committed: close the file, then remove the temporary.
        drop(self.out.take());
        if let Some(tmp) = self.tmp.take() {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// Writes `bytes` to `path` whole (see [`OutputFile`]).
pub fn write_file(path: impl AsRef<Path>, bytes: impl AsRef<[u8]>) -> Result<()> {
    let mut f = OutputFile::create(path)?;
    f.write_bytes(bytes.as_ref())?;
    f.commit()
}

/// Creates the folder `dir` (and its parents); a path in the way that is
/// not a folder is reported as "not a directory".
pub fn create_dir(dir: &Path) -> Result<()> {
    match std::fs::create_dir_all(dir) {
        Ok(()) => Ok(()),
        Err(e) => {
            // create_dir_all says "File exists" when a file is in the way:
            // find it, and say what is wrong with it.
            let blocker = dir
                .ancestors()
                .find(|a| std::fs::metadata(a).is_ok_and(|m| !m.is_dir()));
            match blocker {
                Some(b) if b == dir => Err(output_error(dir, "not a directory")),
                Some(b) => Err(output_error(
                    dir,
                    format!("not a directory: {}", b.display()),
                )),
                None => Err(output_error(dir, e)),
            }
        }
    }
}

/// The PID in the name of a temporary of [`OutputFile`], or of the caches'
/// and cells' former `HEX.tmpPID` temporaries.
fn temp_pid(name: &str) -> Option<u32> {
    if let Some(i) = name.rfind(TMP_MARK) {
        let rest = &name[i + TMP_MARK.len()..];
        let (pid, seq) = rest.split_once('-')?;
        if !seq.is_empty() && seq.bytes().all(|b| b.is_ascii_digit()) {
            return pid.parse().ok();
        }
        return None;
    }
    // Former names: a hexadecimal hash, then `.tmp` and the PID.
    let (stem, ext) = name.rsplit_once('.')?;
    let pid = ext.strip_prefix("tmp")?;
    let hex = !stem.is_empty() && stem.bytes().all(|b| b.is_ascii_hexdigit());
    if hex && stem.len() >= 16 {
        pid.parse().ok()
    } else {
        None
    }
}

/// Whether process `pid` may still be running: None when this system
/// cannot tell (no /proc).
fn alive(pid: u32) -> Option<bool> {
    if pid == std::process::id() {
        return Some(true);
    }
    if !Path::new("/proc/self").exists() {
        return None;
    }
    Some(Path::new(&format!("/proc/{pid}")).exists())
}

/// Removes the temporaries that processes no longer running left in `dir`
/// (see the module docs); returns how many. Best effort: a folder that
/// cannot be read is left alone.
pub fn sweep_temps(dir: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = temp_pid(&name.to_string_lossy()) else {
            continue;
        };
        let Ok(meta) = e.metadata() else { continue };
        if !meta.is_file() {
            continue;
        }
        let stale = match alive(pid) {
            Some(alive) => !alive,
            None => meta
                .modified()
                .ok()
                .and_then(|t| SystemTime::now().duration_since(t).ok())
                .is_some_and(|age| age > STALE_AGE),
        };
        if stale && std::fs::remove_file(e.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// [`sweep_temps`] in the folder that will hold `path` (`.` for a bare
/// file name), before a command writes it.
pub fn sweep_beside(path: &Path) -> usize {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => sweep_temps(dir),
        _ => sweep_temps(Path::new(".")),
    }
}

/// An advisory lock on a folder, held until dropped: the file
/// `DIR/.mcvar.lock`, locked with std's `File::lock` (flock(2) on Linux,
/// released by the system when the process ends, even by `kill -9`), with
/// the holder's PID written into it.
#[derive(Debug)]
pub struct DirLock {
    file: File,
    path: PathBuf,
}

impl DirLock {
    /// The lock file of `dir`.
    pub fn path_in(dir: &Path) -> PathBuf {
        dir.join(".mcvar.lock")
    }

    /// Locks `dir` (which must exist). When another process holds the
    /// lock, `note` is called once with a one-line note (the lock file
    /// and the holder's PID) and the call blocks until the lock is free. On
    /// a file system that has no locks, `note` says so and the call returns.
    pub fn acquire(dir: &Path, note: impl FnOnce(&str)) -> Result<DirLock> {
        let path = Self::path_in(dir);
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| output_error(&path, e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                // The holder writes its PID just after it locks: give it a
                // moment when the file is still empty.
                let mut text = String::new();
                for _ in 0..20 {
                    text.clear();
                    let _ = file.rewind().and_then(|_| file.read_to_string(&mut text));
                    if !text.trim().is_empty() {
                        break;
                    }
                    std::thread::sleep(Duration::from_millis(5));
                }
                let holder = match text.trim().parse::<u32>() {
                    Ok(pid) => format!("pid {pid}"),
                    Err(_) => "another process".to_string(),
                };
                note(&format!(
                    "{} is locked by another run on this folder ({holder}); waiting for it to finish",
                    path.display()
                ));
                file.lock().map_err(|e| output_error(&path, e))?;
            }
            Err(std::fs::TryLockError::Error(e)) if e.kind() == io::ErrorKind::Unsupported => {
                // A file system without locks: run, but say that nothing
                // keeps a second run out.
                note(&format!(
                    "{} cannot be locked ({e}); another run on this folder would not be kept out",
                    path.display()
                ));
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(output_error(&path, e)),
        }
        // The holder's PID, for the note of the next run that waits.
        let pid = format!("{}\n", std::process::id());
        file.set_len(0)
            .and_then(|_| file.rewind())
            .and_then(|_| file.write_all(pid.as_bytes()))
            .map_err(|e| output_error(&path, e))?;
        Ok(DirLock { file, path })
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // No PID of a finished run for the next waiter to name; the lock
        // itself is released when the file is closed.
        let _ = self.file.set_len(0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tempdir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("mcvar-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// The names in `dir`, sorted.
    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    /// A disk that fills after `room` bytes: ENOSPC, like a full file system.
    struct Full {
        room: usize,
        synced: bool,
    }
    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            if self.room == 0 {
                return Err(io::Error::from_raw_os_error(28)); // ENOSPC on Linux
            }
            let n = buf.len().min(self.room);
            self.room -= n;
            Ok(n)
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }
    impl Sink for Full {
        fn sync(&mut self) -> io::Result<()> {
            if self.synced {
                Ok(())
            } else {
                Err(io::Error::from_raw_os_error(5)) // EIO: a delayed write failed
            }
        }
    }

    #[test]
    fn a_committed_file_is_whole_and_no_temporary_stays() {
        let d = tempdir("commit");
        let p = d.join("a.txt");
        std::fs::write(&p, "old").unwrap();
        let mut f = OutputFile::create(&p).unwrap();
        f.write_bytes(b"new content").unwrap();
        // Until the commit the old file is untouched; the temporary is beside it.
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(f.temp().unwrap().parent(), Some(d.as_path()));
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new content");
        assert_eq!(names(&d), ["a.txt"]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_dropped_file_leaves_the_old_one_and_no_temporary() {
        let d = tempdir("drop");
        let p = d.join("a.txt");
        std::fs::write(&p, "old").unwrap();
        let mut f = OutputFile::create(&p).unwrap();
        f.write_bytes(b"half").unwrap();
        drop(f);
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(names(&d), ["a.txt"]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn enospc_on_write_or_sync_fails_and_removes_the_temporary() {
        let d = tempdir("enospc");
        let p = d.join("big.csv");
        // The disk fills after 10 bytes: the write (through the buffer)
        // fails; dropping the file removes the temporary.
        let mut f = OutputFile::with_sink(
            &p,
            Box::new(Full {
                room: 10,
                synced: true,
            }),
        )
        .unwrap();
        let e = f.write_bytes(&vec![b'x'; 1 << 20]).unwrap_err();
        assert!(
            matches!(&e, Error::Output { path, message } if path.ends_with("big.csv") && message.contains("os error 28")),
            "{e}"
        );
        drop(f);
        assert!(names(&d).is_empty(), "{:?}", names(&d));
        // The bytes fit the buffer, and the failure shows only at the
        // commit's flush: the commit fails, nothing is renamed into place.
        let mut f = OutputFile::with_sink(
            &p,
            Box::new(Full {
                room: 3,
                synced: true,
            }),
        )
        .unwrap();
        f.write_bytes(b"0123456789").unwrap();
        let e = f.commit().unwrap_err();
        assert!(e.to_string().contains("os error 28"), "{e}");
        assert!(names(&d).is_empty(), "{:?}", names(&d));
        // Everything written, but fsync reports a failed delayed write.
        let mut f = OutputFile::with_sink(
            &p,
            Box::new(Full {
                room: 100,
                synced: false,
            }),
        )
        .unwrap();
        f.write_bytes(b"0123456789").unwrap();
        let e = f.commit().unwrap_err();
        assert!(e.to_string().contains("os error 5"), "{e}");
        assert!(names(&d).is_empty(), "{:?}", names(&d));
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_device_is_written_in_place_and_its_errors_are_reported() {
        if !Path::new("/dev/full").exists() {
            return;
        }
        // /dev/full: every write fails with ENOSPC. Not renamed over.
        let e = write_file("/dev/full", vec![0u8; 100_000]).unwrap_err();
        assert!(
            matches!(&e, Error::Output { path, message } if path == "/dev/full" && message.contains("os error 28")),
            "{e}"
        );
        // A small write fits the buffer: the failure is the flush at commit.
        assert!(write_file("/dev/full", b"x").is_err());
        assert!(!Path::new("/dev/full").metadata().unwrap().is_file());
        write_file("/dev/null", b"fine").unwrap();
        assert!(!Path::new("/dev/null").metadata().unwrap().is_file());
    }

    #[cfg(unix)]
    #[test]
    fn an_open_file_named_through_proc_is_written_in_place() {
        use std::os::fd::AsRawFd;
        use std::os::unix::fs::MetadataExt;
        // `--out /dev/stdout` with stdout redirected to a file: the open
        // file itself is written (truncated), not replaced by a rename.
        let d = tempdir("proc");
        let p = d.join("redirected.txt");
        std::fs::write(&p, "old contents, longer").unwrap();
        let ino = p.metadata().unwrap().ino();
        let open = File::options().write(true).open(&p).unwrap();
        let via = format!("/proc/self/fd/{}", open.as_raw_fd());
        if !Path::new(&via).exists() {
            return;
        }
        write_file(&via, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        assert_eq!(p.metadata().unwrap().ino(), ino, "renamed over");
        assert_eq!(names(&d), ["redirected.txt"]);
        drop(open);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn unwritable_targets_fail_at_create() {
        let d = tempdir("create");
        std::fs::write(d.join("file"), "x").unwrap();
        for bad in [d.join("missing/a.png"), d.join("file/a.png")] {
            let e = OutputFile::create(&bad).unwrap_err();
            assert!(matches!(&e, Error::Output { path, .. } if path == &bad.display().to_string()));
        }
        let e = OutputFile::create(&d).unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        let e = create_dir(&d.join("file")).unwrap_err();
        assert!(e.to_string().ends_with("not a directory"), "{e}");
        let e = create_dir(&d.join("file/sub")).unwrap_err();
        assert!(e.to_string().contains("not a directory"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn temporaries_of_dead_processes_are_swept_and_others_kept() {
        let d = tempdir("sweep");
        // A PID above Linux's maximum (2^22) names no process.
        let dead = 4_194_305u32;
        let me = std::process::id();
        let files = [
            format!(".a.csv{TMP_MARK}{dead}-0"),
            format!("0123456789abcdef.tmp{dead}"),
            format!(".b.csv{TMP_MARK}{me}-7"),
            "results.csv".to_string(),
            format!("notes.tmp{dead}"),
        ];
        for f in &files {
            std::fs::write(d.join(f), "").unwrap();
        }
        let removed = sweep_temps(&d);
        if alive(dead).is_some() {
            assert_eq!(removed, 2);
            let mut kept = vec![files[2].clone(), files[3].clone(), files[4].clone()];
            kept.sort();
            assert_eq!(names(&d), kept);
        }
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn temp_names_are_recognised() {
        assert_eq!(temp_pid(".x.json.mcvar-tmp12-3"), Some(12));
        assert_eq!(temp_pid("00ff00ff00ff00ff.tmp99"), Some(99));
        assert_eq!(temp_pid(".x.json.mcvar-tmp12-"), None);
        assert_eq!(temp_pid("report.tmp5"), None);
        assert_eq!(temp_pid("a.json"), None);
    }

    #[test]
    fn a_second_lock_waits_for_the_first() {
        let d = tempdir("lock");
        let first = DirLock::acquire(&d, |_| panic!("free")).unwrap();
        let pid = std::fs::read_to_string(first.path()).unwrap();
        assert_eq!(pid.trim(), std::process::id().to_string());
        let (tx, rx) = std::sync::mpsc::channel();
        let d2 = d.clone();
        let t = std::thread::spawn(move || {
            let mut note = String::new();
            let lock = DirLock::acquire(&d2, |n| note = n.to_string()).unwrap();
            tx.send(()).unwrap();
            drop(lock);
            note
        });
        // The second holder cannot get in while the first holds it.
        assert!(rx.recv_timeout(Duration::from_millis(300)).is_err());
        drop(first);
        rx.recv_timeout(Duration::from_secs(10)).unwrap();
        let note = t.join().unwrap();
        assert!(
            note.contains(".mcvar.lock") && note.contains(&format!("pid {}", std::process::id())),
            "{note}"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }
}
