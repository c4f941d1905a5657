//! Point files of many realizations, read as a sampler reads them (issue 14):
//! scanned once, streaming, then realization r re-read on demand in O(N·d)
//! memory, so that a file of any size (10 GB of small sets) is studied in
//! bounded memory.
//!
//! Two formats. The txt format of utk and psa ([`super::points`]; what
//! `mcvar sample` writes): one point per line, coordinates separated by
//! whitespace, a line starting with `#` between realizations, blank lines
//! ignored. And numpy's `.npy` (read with the npyz crate): float64 or
//! float32, little or big endian, C order, shape (R, N, d) or (N, d) for one
//! realization. A file named `*.npy` must be NPY; any other is NPY when it
//! starts with the magic `\x93NUMPY`, else txt.
//!
//! [`PointFile::scan`] checks everything once and records N, d, R, a digest
//! (FNV-1a 64 of the file's bytes, [`crate::rng::fnv1a64_update`]) and, for
//! txt, the byte offset of each realization; every failure is one
//! [`Error::Input`] naming the file and, where it applies, the realization
//! and line: an empty file, mixed N, a dimension other than the one asked
//! for, NaN or infinite or unparsable coordinates, torus coordinates outside
//! [0, 1] (those inside are taken modulo 1, so 1 is 0), sphere points with
//! ‖s‖ off 1 by more than [`UNIT_TOLERANCE`], hemisphere points with z < 0,
//! Fortran-ordered or other-typed arrays. The caps of the txt reader hold
//! ([`MAX_LINE_BYTES`]); one realization is at most [`MAX_POINTS`] points and
//! [`MAX_COORDS`] coordinates and is checked against the memory budget.

use super::points::{MAX_COORDS, MAX_POINTS, read_line};
use crate::domain::PointSet;
use crate::domain::torus::wrap;
use crate::error::{Error, Param, Result, excerpt};
use crate::rng::{FNV1A64_START, fnv1a64_update};
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// How far a sphere point's norm may be from 1 (the messages print it as 1e-9).
pub const UNIT_TOLERANCE: f64 = 1e-9;

/// The most realizations a file may hold (2^26: the offsets of a txt file
/// take 512 MiB at most).
pub const MAX_REALIZATIONS: usize = 1 << 26;

/// The longest NPY header read (the header dict and its padding), in bytes.
pub const MAX_NPY_HEADER: usize = 64 * 1024;

/// Where the points live, which decides what a valid point is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Geometry {
    /// The torus T^d: d coordinates in [0, 1], taken modulo 1.
    Torus(usize),
    /// S² (or, with `hemisphere`, H²: z ≥ 0): unit vectors x y z.
    Sphere {
        /// Points must have z ≥ 0.
        hemisphere: bool,
    },
}

impl Geometry {
    /// The coordinates of one point: d on the torus, 3 on the sphere.
    pub fn dim(self) -> usize {
        match self {
            Geometry::Torus(d) => d,
            Geometry::Sphere { .. } => 3,
        }
    }

    /// Checks one point (and wraps torus coordinates); the error says what is wrong.
    pub fn check(self, p: &mut [f64]) -> std::result::Result<(), String> {
        if let Some(x) = p.iter().find(|x| !x.is_finite()) {
            return Err(format!("coordinate {x} is not finite"));
        }
        match self {
            Geometry::Torus(_) => {
                for x in p.iter_mut() {
                    if !(0.0..=1.0).contains(x) {
                        return Err(format!(
                            "coordinate {} is outside [0, 1]",
                            crate::params::num(*x)
                        ));
                    }
                    *x = wrap(*x);
                }
            }
            Geometry::Sphere { hemisphere } => {
                let norm = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                if (norm - 1.0).abs() > UNIT_TOLERANCE {
                    return Err(format!(
                        "|p| = {}: not a unit vector (within 1e-9)",
                        crate::params::num(norm)
                    ));
                }
                if hemisphere && p[2] < 0.0 {
                    return Err(format!(
                        "z = {} < 0: not on the upper hemisphere",
                        crate::params::num(p[2])
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The element type of an NPY array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum NpyFloat {
    F32,
    F64,
}

#[derive(Debug, Clone)]
enum Layout {
    /// txt: the byte offset of each realization's first point line.
    Text { offsets: Vec<u64> },
    /// NPY: the element type.
    Npy(NpyFloat),
}

/// A scanned point file: its shape and digest, and where each realization starts.
#[derive(Debug, Clone)]
pub struct PointFile {
    path: PathBuf,
    name: String,
    geometry: Geometry,
    layout: Layout,
    /// Points per realization.
    pub n: usize,
    /// Realizations R.
    pub realizations: usize,
    /// FNV-1a 64 of the file's bytes.
    pub digest: u64,
}

/// A reader that hashes what it reads and counts it.
struct Hashing<R> {
    inner: R,
    hash: u64,
    read: u64,
}

impl<R: Read> Read for Hashing<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.hash = fnv1a64_update(self.hash, &buf[..n]);
        self.read += n as u64;
        Ok(n)
    }
}

fn input(name: &str, message: String) -> Error {
    Error::Input {
        path: name.to_string(),
        message,
    }
}

/// True when `bytes` start with NPY's magic string.
pub fn is_npy(bytes: &[u8]) -> bool {
    bytes.starts_with(b"\x93NUMPY")
}

impl PointFile {
    /// Scans `path` once, checking every point for `geometry`.
    pub fn scan(path: &Path, geometry: Geometry) -> Result<PointFile> {
        let name = path.display().to_string();
        let file = std::fs::File::open(path).map_err(|e| input(&name, e.to_string()))?;
        let mut reader = BufReader::new(Hashing {
            inner: file,
            hash: FNV1A64_START,
            read: 0,
        });
        let head = reader.fill_buf().map_err(|e| input(&name, e.to_string()))?;
        let npy = is_npy(head);
        let named_npy = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
        if named_npy && !npy {
            return Err(input(
                &name,
                "not an NPY file (it does not start with \\x93NUMPY)".into(),
            ));
        }
        let mut f = if npy {
            scan_npy(reader, &name, geometry)?
        } else {
            scan_text(reader, &name, geometry)?
        };
        f.path = path.to_path_buf();
        Ok(f)
    }

    /// The file's path as errors name it.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The dimension d of the points.
    pub fn dim(&self) -> usize {
        self.geometry.dim()
    }

    /// Realization r (0-based) of the file, re-read from disk and checked again.
    pub fn read(&self, r: usize) -> Result<PointSet> {
        if r >= self.realizations {
            return Err(input(
                &self.name,
                format!(
                    "it holds {} realizations; realization {} was asked for",
                    self.realizations,
                    r + 1
                ),
            ));
        }
        let d = self.dim();
        let file = std::fs::File::open(&self.path).map_err(|e| input(&self.name, e.to_string()))?;
        let changed = |what: &str| {
            input(
                &self.name,
                format!(
                    "realization {} {what} since the file was checked (was it changed?)",
                    r + 1
                ),
            )
        };
        let mut set = PointSet::with_capacity(d, self.n);
        let mut p = vec![0.0; d];
        match &self.layout {
            Layout::Text { offsets } => {
                let mut reader = BufReader::new(file);
                reader
                    .seek(SeekFrom::Start(offsets[r]))
                    .map_err(|e| input(&self.name, e.to_string()))?;
                let mut buf = Vec::new();
                for lineno in 1usize.. {
                    let Some((line, _)) = read_line(&mut reader, &mut buf, lineno, &self.name)?
                    else {
                        break;
                    };
                    let line = line.trim();
                    if line.is_empty() {
                        continue;
                    }
                    if line.starts_with('#') || set.coords.len() == d * self.n {
                        break;
                    }
                    let mut k = 0;
                    for t in line.split_whitespace() {
                        if k == d {
                            return Err(changed("has a point of another dimension"));
                        }
                        p[k] = t.parse().map_err(|_| changed("has a bad number"))?;
                        k += 1;
                    }
                    if k != d {
                        return Err(changed("has a point of another dimension"));
                    }
                    self.geometry
                        .check(&mut p)
                        .map_err(|_| changed("has a bad point"))?;
                    set.coords.extend_from_slice(&p);
                }
            }
            Layout::Npy(float) => {
                let (header, reader) = open_npy(BufReader::new(file), &self.name)?;
                let start = (r * self.n * d) as u64;
                let npy = npyz::NpyFile::with_header(header, reader);
                let values: Box<dyn Iterator<Item = std::io::Result<f64>>> = match float {
                    NpyFloat::F64 => {
                        let mut data = npy.data::<f64>().map_err(|e| changed(&e.to_string()))?;
                        if start + (self.n * d) as u64 > data.total_len() {
                            return Err(changed("is not there"));
                        }
                        data.seek_to(start).map_err(|e| changed(&e.to_string()))?;
                        Box::new(data)
                    }
                    NpyFloat::F32 => {
                        let mut data = npy.data::<f32>().map_err(|e| changed(&e.to_string()))?;
                        if start + (self.n * d) as u64 > data.total_len() {
                            return Err(changed("is not there"));
                        }
                        data.seek_to(start).map_err(|e| changed(&e.to_string()))?;
                        Box::new(data.map(|x| x.map(f64::from)))
                    }
                };
                for (i, x) in values.take(self.n * d).enumerate() {
                    p[i % d] = x.map_err(|_| changed("is cut short"))?;
                    if i % d == d - 1 {
                        self.geometry
                            .check(&mut p)
                            .map_err(|_| changed("has a bad point"))?;
                        set.coords.extend_from_slice(&p);
                    }
                }
            }
        }
        if set.coords.len() != d * self.n {
            return Err(changed("has another number of points"));
        }
        Ok(set)
    }
}

/// Refuses one realization of `n` points in d over the caps or the budget.
fn check_size(name: &str, n: usize, d: usize) -> Result<()> {
    if n > MAX_POINTS || n.saturating_mul(d) > MAX_COORDS {
        return Err(input(
            name,
            format!("a realization of more than {MAX_POINTS} points or {MAX_COORDS} coordinates"),
        ));
    }
    crate::budget::check_memory(
        Param::Input,
        excerpt(name),
        crate::budget::bytes_of::<f64>(n as f64 * d as f64),
        &format!("a realization of N = {n} points in d = {d}"),
    )
}

fn scan_text<R: Read>(
    mut reader: BufReader<Hashing<R>>,
    name: &str,
    geometry: Geometry,
) -> Result<PointFile> {
    let d = geometry.dim();
    let mut offsets: Vec<u64> = Vec::new();
    let mut n: Option<usize> = None;
    let mut count = 0usize; // points in the current realization
    let mut pos = 0u64; // byte offset of the line being read
    let mut p = vec![0.0; d];
    let mut buf = Vec::new();
    let end_of = |count: usize, n: &mut Option<usize>, r: usize| -> Result<()> {
        if count == 0 {
            return Ok(());
        }
        match *n {
            None => {
                check_size(name, count, d)?;
                *n = Some(count);
                Ok(())
            }
            Some(first) if first != count => Err(input(
                name,
                format!("realization {r} has {count} points, the first has {first}"),
            )),
            Some(_) => Ok(()),
        }
    };
    for lineno in 1usize.. {
        let Some((line, got)) = read_line(&mut reader, &mut buf, lineno, name)? else {
            break;
        };
        let start = pos;
        pos += got as u64;
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with('#') {
            end_of(count, &mut n, offsets.len())?;
            count = 0;
            continue;
        }
        if count == 0 {
            if offsets.len() == MAX_REALIZATIONS {
                return Err(input(
                    name,
                    format!("line {lineno}: more than {MAX_REALIZATIONS} realizations"),
                ));
            }
            offsets.push(start);
        }
        let r = offsets.len();
        let mut k = 0;
        for t in line.split_whitespace() {
            if k < d {
                p[k] = t.parse().map_err(|_| {
                    input(
                        name,
                        format!(
                            "realization {r}, line {lineno}: `{}` is not a number",
                            excerpt(t)
                        ),
                    )
                })?;
            }
            k += 1;
        }
        if k != d {
            return Err(input(
                name,
                format!(
                    "realization {r}, line {lineno}: {k} coordinates; {} needs {d}",
                    match geometry {
                        Geometry::Torus(_) => format!("the torus of d = {d}"),
                        Geometry::Sphere { .. } => "the sphere (x y z)".to_string(),
                    }
                ),
            ));
        }
        geometry
            .check(&mut p)
            .map_err(|m| input(name, format!("realization {r}, line {lineno}: {m}")))?;
        count += 1;
        if n.is_some_and(|first| count > first) {
            return Err(input(
                name,
                format!(
                    "realization {r} has more than {} points, the first has {}",
                    n.unwrap_or(0),
                    n.unwrap_or(0)
                ),
            ));
        }
        if count > MAX_POINTS {
            check_size(name, count, d)?;
        }
    }
    end_of(count, &mut n, offsets.len())?;
    let Some(n) = n else {
        return Err(input(name, "no points".into()));
    };
    // Read to the end so that the digest covers every byte.
    std::io::copy(&mut reader, &mut std::io::sink()).map_err(|e| input(name, e.to_string()))?;
    Ok(PointFile {
        path: PathBuf::new(),
        name: name.to_string(),
        geometry,
        n,
        realizations: offsets.len(),
        layout: Layout::Text { offsets },
        digest: reader.get_ref().hash,
    })
}

/// Opens an NPY stream: its header, checked to be at most
/// [`MAX_NPY_HEADER`] bytes before npyz reads it (the pre-header's length
/// field is all that is looked at here), and the reader at its data.
fn open_npy<R: Read>(mut reader: R, name: &str) -> Result<(npyz::NpyHeader, R)> {
    let bad = |m: String| input(name, format!("not a valid NPY file: {m}"));
    // Magic (6 bytes), version (2), header length (2 in version 1, 4 after).
    let mut pre = vec![0u8; 10];
    reader
        .read_exact(&mut pre)
        .map_err(|_| bad("shorter than its pre-header".into()))?;
    let len = if pre[6] == 1 {
        usize::from(u16::from_le_bytes([pre[8], pre[9]]))
    } else {
        let mut more = [0u8; 2];
        reader
            .read_exact(&mut more)
            .map_err(|_| bad("shorter than its pre-header".into()))?;
        pre.extend_from_slice(&more);
        u32::from_le_bytes([pre[8], pre[9], pre[10], pre[11]]) as usize
    };
    if len > MAX_NPY_HEADER {
        return Err(bad(format!(
            "a header of {len} bytes (at most {MAX_NPY_HEADER})"
        )));
    }
    let mut chained = std::io::Cursor::new(pre).chain(reader);
    let header = npyz::NpyHeader::from_reader(&mut chained).map_err(|e| bad(e.to_string()))?;
    let (pre, reader) = chained.into_inner();
    // npyz reads the pre-header first, so the cursor is spent.
    if pre.position() != pre.get_ref().len() as u64 {
        return Err(bad("a header shorter than its pre-header".into()));
    }
    Ok((header, reader))
}

fn scan_npy<R: Read>(
    reader: BufReader<Hashing<R>>,
    name: &str,
    geometry: Geometry,
) -> Result<PointFile> {
    let d = geometry.dim();
    let (header, mut reader) = open_npy(reader, name)?;
    let npy = npyz::NpyFile::with_header(header, &mut reader);
    if npy.order() == npyz::Order::Fortran {
        return Err(input(
            name,
            "the array is in Fortran order; save it in C order (numpy.ascontiguousarray)".into(),
        ));
    }
    let float = match npy.dtype() {
        npyz::DType::Plain(t)
            if t.type_char() == npyz::TypeChar::Float
                && matches!(
                    t.endianness(),
                    npyz::Endianness::Little | npyz::Endianness::Big
                )
                && (t.size_field() == 4 || t.size_field() == 8) =>
        {
            if t.size_field() == 4 {
                NpyFloat::F32
            } else {
                NpyFloat::F64
            }
        }
        other => {
            return Err(input(
                name,
                format!(
                    "dtype {}; float64 or float32 (<f8, >f8, <f4, >f4) is read",
                    excerpt(&other.descr().to_string())
                ),
            ));
        }
    };
    let shape = npy.shape().to_vec();
    let (r, n, dd) = match shape[..] {
        [r, n, dd] => (r, n, dd),
        [n, dd] => (1, n, dd),
        _ => {
            return Err(input(
                name,
                format!("shape {shape:?}; (R, N, d) or (N, d) is read"),
            ));
        }
    };
    if dd != d as u64 {
        return Err(input(
            name,
            format!(
                "shape {shape:?}: {dd} coordinates; {} needs {d}",
                match geometry {
                    Geometry::Torus(_) => format!("the torus of d = {d}"),
                    Geometry::Sphere { .. } => "the sphere (x y z)".to_string(),
                }
            ),
        ));
    }
    if r == 0 || n == 0 {
        return Err(input(name, format!("shape {shape:?}: no points")));
    }
    if r > MAX_REALIZATIONS as u64 {
        return Err(input(
            name,
            format!("shape {shape:?}: more than {MAX_REALIZATIONS} realizations"),
        ));
    }
    let (r, n) = (r as usize, n.min(u64::from(u32::MAX)) as usize);
    check_size(name, n, d)?;
    let mut p = vec![0.0; d];
    let per = n * d;
    let mut check = |i: usize, x: std::io::Result<f64>| -> Result<()> {
        let x = x.map_err(|e| {
            input(
                name,
                format!(
                    "realization {}: the data end early ({})",
                    i / per + 1,
                    excerpt(&e.to_string())
                ),
            )
        })?;
        p[i % d] = x;
        if i % d == d - 1 {
            geometry.check(&mut p).map_err(|m| {
                input(
                    name,
                    format!(
                        "realization {}, point {}: {m}",
                        i / per + 1,
                        (i % per) / d + 1
                    ),
                )
            })?;
        }
        Ok(())
    };
    match float {
        NpyFloat::F64 => {
            let mut data = npy.data::<f64>().map_err(|e| input(name, e.to_string()))?;
            for i in 0..r * per {
                check(i, data.next().unwrap_or_else(eof))?;
            }
        }
        NpyFloat::F32 => {
            let mut data = npy.data::<f32>().map_err(|e| input(name, e.to_string()))?;
            for i in 0..r * per {
                check(i, data.next().unwrap_or_else(eof).map(f64::from))?;
            }
        }
    }
    std::io::copy(&mut reader, &mut std::io::sink()).map_err(|e| input(name, e.to_string()))?;
    Ok(PointFile {
        path: PathBuf::new(),
        name: name.to_string(),
        geometry,
        n,
        realizations: r,
        layout: Layout::Npy(float),
        digest: reader.get_ref().hash,
    })
}

fn eof<T>() -> std::io::Result<T> {
    Err(std::io::Error::from(std::io::ErrorKind::UnexpectedEof))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, bytes: &[u8]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("mcvar-point-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    fn message<T: std::fmt::Debug>(r: Result<T>) -> String {
        match r {
            Err(Error::Input { message, .. }) => message,
            other => panic!("expected Error::Input, got {other:?}"),
        }
    }

    #[test]
    fn text_realizations_are_indexed_and_reread() {
        let p = write("a.txt", b"0.25 1\n0 0.5\n#\n\n0.125 0.75\n0.5 0.5\n# end\n");
        let f = PointFile::scan(&p, Geometry::Torus(2)).unwrap();
        assert_eq!((f.n, f.realizations), (2, 2));
        // 1 is taken modulo 1: 0.
        assert_eq!(f.read(0).unwrap().coords, vec![0.25, 0.0, 0.0, 0.5]);
        assert_eq!(f.read(1).unwrap().coords, vec![0.125, 0.75, 0.5, 0.5]);
        assert!(message(f.read(2)).contains("holds 2 realizations"));
        // The digest is FNV-1a 64 of the bytes.
        assert_eq!(f.digest, crate::rng::fnv1a64(&std::fs::read(&p).unwrap()));
    }

    #[test]
    fn text_errors_name_realization_and_line() {
        let cases: &[(&[u8], &str)] = &[
            (b"", "no points"),
            (
                b"0.1 0.2\n#\n0.1 0.2\n0.3 0.4\n",
                "realization 2 has more than 1",
            ),
            (
                b"0.1 0.2\n0.3 0.4\n#\n0.1 0.2\n",
                "realization 2 has 1 points, the first has 2",
            ),
            (b"0.1 0.2 0.3\n", "realization 1, line 1: 3 coordinates"),
            (b"0.1 nan\n", "line 1: coordinate NaN is not finite"),
            (
                b"0.1 0.2\n0.1 -inf\n",
                "line 2: coordinate -inf is not finite",
            ),
            (b"0.1 x\n", "line 1: `x` is not a number"),
            (b"0.1 1.5\n", "coordinate 1.5 is outside [0, 1]"),
        ];
        for (bytes, want) in cases {
            let m = message(PointFile::scan(&write("e.txt", bytes), Geometry::Torus(2)));
            assert!(m.contains(want), "{m} / {want}");
        }
        let m = message(PointFile::scan(
            &write("s.txt", b"0 0 1\n0.6 0.8 1e-4\n"),
            Geometry::Sphere { hemisphere: false },
        ));
        assert!(
            m.contains("line 2: |p| = ") && m.contains("not a unit vector"),
            "{m}"
        );
        let m = message(PointFile::scan(
            &write("h.txt", b"0 0 1\n0 0.6 -0.8\n"),
            Geometry::Sphere { hemisphere: true },
        ));
        assert!(m.contains("line 2: z = -0.8 < 0"), "{m}");
    }

    /// An NPY file written by hand (NPY format 1.0: magic, version, header
    /// length, dict padded with spaces to a multiple of 64 and a newline).
    fn npy(descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
        let mut dict = format!(
            "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}",
            if fortran { "True" } else { "False" }
        );
        while (10 + dict.len() + 1) % 64 != 0 {
            dict.push(' ');
        }
        dict.push('\n');
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
        out.extend_from_slice(dict.as_bytes());
        out.extend_from_slice(data);
        out
    }

    #[test]
    fn npy_in_both_types_and_byte_orders() {
        let xs = [0.25f64, 0.5, 0.75, 1.0, 0.125, 0.0];
        let le: Vec<u8> = xs.iter().flat_map(|x| x.to_le_bytes()).collect();
        let be: Vec<u8> = xs.iter().flat_map(|x| x.to_be_bytes()).collect();
        let f4: Vec<u8> = xs.iter().flat_map(|&x| (x as f32).to_le_bytes()).collect();
        for (descr, data) in [("<f8", &le), (">f8", &be), ("<f4", &f4)] {
            let p = write("a.npy", &npy(descr, false, "(3, 1, 2)", data));
            let f = PointFile::scan(&p, Geometry::Torus(2)).unwrap();
            assert_eq!((f.n, f.realizations), (1, 3), "{descr}");
            assert_eq!(f.read(1).unwrap().coords, vec![0.75, 0.0], "{descr}");
            assert_eq!(f.read(2).unwrap().coords, vec![0.125, 0.0], "{descr}");
            assert_eq!(f.digest, crate::rng::fnv1a64(&std::fs::read(&p).unwrap()));
        }
        let p = write("b.npy", &npy("<f8", false, "(3, 2)", &le));
        let f = PointFile::scan(&p, Geometry::Torus(2)).unwrap();
        assert_eq!((f.n, f.realizations), (3, 1));
        let cases = [
            (npy("<f8", true, "(3, 2)", &le), "Fortran order"),
            (npy("<i8", false, "(3, 2)", &le), "dtype '<i8'"),
            (npy("<f8", false, "(2, 3)", &le), "3 coordinates"),
            (npy("<f8", false, "(4, 2)", &le), "the data end early"),
            (npy("<f8", false, "(0, 2)", &[]), "no points"),
            (b"0.1 0.2\n".to_vec(), "not an NPY file"),
        ];
        for (bytes, want) in cases {
            let m = message(PointFile::scan(&write("c.npy", &bytes), Geometry::Torus(2)));
            assert!(m.contains(want), "{m} / {want}");
        }
    }
}
