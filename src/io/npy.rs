//! NPY output (NumPy's array format, version 1.0: `numpy.load` reads it), for
//! `sample --format npy` (the realizations as one (R, N, d) array) and
//! `spectrum --format npy` (the mean periodogram's grid, or the angular
//! spectrum). Written through npyz (<https://docs.rs/npyz>), the
//! well-kept crate that also reads NPY point sets, as little-endian float64
//! (`<f8`) in C order; values are streamed, never collected.

use std::io::{self, Write};

/// A float64 array of `shape` being written to `out` in C order; push exactly
/// Π shape values, then [`NpyOut::finish`].
pub struct NpyOut<W: Write> {
    writer: npyz::NpyWriter<f64, W>,
}

impl<W: Write> NpyOut<W> {
    /// Writes the header of a `<f8` array of `shape` to `out`.
    pub fn begin(out: W, shape: &[u64]) -> io::Result<Self> {
        use npyz::WriterBuilder;
        let writer = npyz::WriteOptions::new()
            .default_dtype()
            .shape(shape)
            .writer(out)
            .begin_nd()?;
        Ok(NpyOut { writer })
    }

    /// Appends values in C order.
    pub fn extend(&mut self, values: &[f64]) -> io::Result<()> {
        self.writer.extend(values.iter().copied())
    }

    /// Checks that the shape is filled and flushes.
    pub fn finish(self) -> io::Result<()> {
        self.writer.finish()
    }
}

/// A whole array as NPY bytes (small outputs: the spectrum grids).
pub fn to_bytes(shape: &[u64], values: &[f64]) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    let mut out = NpyOut::begin(&mut bytes, shape)?;
    out.extend(values)?;
    out.finish()?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The NPY 1.0 layout, from NumPy's format specification
    /// (numpy/lib/format.py, "Format Version 1.0"): the magic `\x93NUMPY`,
    /// version bytes 1 0, a little-endian u16 header length, an ASCII dict
    /// padded with spaces and ended by `\n` so that the data starts at a
    /// multiple of 16 (64 since NumPy 1.x writers; both are accepted), then
    /// the raw values. Parsed here by hand, independently of npyz.
    #[test]
    fn bytes_follow_the_npy_1_0_layout() {
        let values = [0.5, -1.25, 3.0, 1e-300, f64::MAX, 0.0];
        let bytes = to_bytes(&[2, 3], &values).unwrap();
        assert_eq!(&bytes[..6], b"\x93NUMPY");
        assert_eq!(&bytes[6..8], &[1, 0]);
        let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        let start = 10 + len;
        assert_eq!(start % 16, 0, "data aligned");
        let header = std::str::from_utf8(&bytes[10..start]).unwrap();
        assert!(header.ends_with('\n'), "{header:?}");
        let compact: String = header.chars().filter(|c| !c.is_whitespace()).collect();
        assert!(compact.contains("'descr':'<f8'"), "{header}");
        assert!(compact.contains("'fortran_order':False"), "{header}");
        assert_eq!(shape_of(&compact), vec![2, 3], "{header}");
        let data: Vec<f64> = bytes[start..]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(data, values);
    }

    /// The tuple after `'shape':`, a trailing comma allowed (Python syntax).
    pub(crate) fn shape_of(compact: &str) -> Vec<u64> {
        let from = compact.find("'shape':(").expect("a shape") + "'shape':(".len();
        let to = from + compact[from..].find(')').expect("a closed tuple");
        compact[from..to]
            .split(',')
            .filter(|t| !t.is_empty())
            .map(|t| t.parse().expect("an integer"))
            .collect()
    }

    #[test]
    fn a_short_array_is_an_error_not_a_file() {
        let mut bytes = Vec::new();
        let mut out = NpyOut::begin(&mut bytes, &[4]).unwrap();
        out.extend(&[1.0, 2.0]).unwrap();
        assert!(out.finish().is_err());
    }
}
