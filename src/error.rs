//! The crate's error type: every failure names what went wrong and what is allowed.
//!
//! Errors are values, never panics. A bad parameter is named by a [`Param`],
//! the library's own vocabulary (N, d, `sampler key poisson-disk:rho`): the
//! library knows no command-line flags. The CLI maps each [`Param`] to its
//! flag (`--n`, `--dim`) when it prints an error, and exits with code 2 for
//! every variant except [`Error::Output`] (a failure to write results, exit
//! code 1).

use std::fmt;

/// The parameter an [`Error::InvalidParameter`] is about.
///
/// The first group are the parameters of a run (the CLI gives each its own
/// flag); the spec variants name a sampler's or integrand's `NAME:key=value`
/// text; the rest are values read from inputs. `Display` prints the
/// library's name for each (`N`, `d`, `sampler key step:alpha`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Param {
    /// The number of samples N.
    N,
    /// The dimension d of the torus.
    Dim,
    /// The number of trials (independent estimates) of a variance.
    Trials,
    /// The number of realizations of a sampler.
    Realizations,
    /// The number of realizations of a measured spectrum behind a prediction.
    SpectrumRealizations,
    /// The largest frequency K of a torus spectrum.
    MaxFreq,
    /// The NUFFT's error tolerance.
    Tolerance,
    /// The largest degree L of an angular spectrum.
    Lmax,
    /// An input of point sets.
    Input,
    /// The width of an image, in pixels.
    Width,
    /// The height of an image, in pixels.
    Height,
    /// The number of light paths pooled per estimate.
    Pool,
    /// The radius of a scene's light, in mm.
    Radius,
    /// The number of rays per pixel of a reference render.
    ReferenceRays,
    /// How a variance is predicted (`PredictMode`).
    Predict,
    /// The domain a sampler or integrand lives on.
    Domain,
    /// A sampler spec as a whole (its name, or its syntax).
    Sampler,
    /// An integrand spec as a whole (its name, or its syntax).
    Integrand,
    /// One key of a sampler spec, `sampler key NAME:KEY`.
    SamplerKey {
        /// The sampler's name.
        sampler: String,
        /// The key.
        key: String,
    },
    /// One key of an integrand spec, `integrand key NAME:KEY`.
    IntegrandKey {
        /// The integrand's name.
        integrand: String,
        /// The key.
        key: String,
    },
    /// The size of an image or environment map.
    ImageSize,
    /// One value of an image.
    PixelValue,
    /// The length of an angular power spectrum P_F(l).
    AngularPower,
    /// A measured spectrum as a whole.
    Spectrum,
    /// A sampler as a whole, named, when it fails at some N (`sampler bnot`).
    SamplerName(String),
    /// One (frequency, power) point of a measured spectrum.
    SpectrumPoint,
    /// The family of a spectral profile bound.
    BoundFamily,
    /// A parameter the library has no name for, printed as given; the CLI
    /// names its own flags (`--estimator`) with it.
    Other(String),
}

impl Param {
    /// [`Param::SamplerKey`] from borrowed names.
    pub fn sampler_key(sampler: &str, key: &str) -> Param {
        Param::SamplerKey {
            sampler: sampler.to_string(),
            key: key.to_string(),
        }
    }

    /// [`Param::IntegrandKey`] from borrowed names.
    pub fn integrand_key(integrand: &str, key: &str) -> Param {
        Param::IntegrandKey {
            integrand: integrand.to_string(),
            key: key.to_string(),
        }
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            Param::N => "N",
            Param::Dim => "d",
            Param::Trials => "trials",
            Param::Realizations => "realizations",
            Param::SpectrumRealizations => "spectrum realizations",
            Param::MaxFreq => "K",
            Param::Tolerance => "tolerance",
            Param::Lmax => "L",
            Param::Input => "input",
            Param::Width => "width",
            Param::Height => "height",
            Param::Pool => "pool",
            Param::Radius => "radius",
            Param::ReferenceRays => "reference rays",
            Param::Predict => "prediction mode",
            Param::Domain => "domain",
            Param::Sampler => "sampler",
            Param::Integrand => "integrand",
            Param::SamplerKey { sampler, key } => {
                return write!(f, "sampler key {}:{}", excerpt(sampler), excerpt(key));
            }
            Param::IntegrandKey { integrand, key } => {
                return write!(f, "integrand key {}:{}", excerpt(integrand), excerpt(key));
            }
            Param::ImageSize => "image size",
            Param::PixelValue => "pixel value",
            Param::AngularPower => "angular power length",
            Param::Spectrum => "spectrum",
            Param::SamplerName(name) => return write!(f, "sampler {}", excerpt(name)),
            Param::SpectrumPoint => "spectrum point",
            Param::BoundFamily => "bound family",
            Param::Other(name) => name,
        };
        f.write_str(name)
    }
}

/// A failure of mcvar, with a one-line description.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// A parameter is out of range or malformed; `allowed` says what would be
    /// accepted.
    InvalidParameter {
        /// The parameter.
        param: Param,
        /// The value given.
        value: String,
        /// What is allowed instead.
        allowed: String,
    },
    /// A closed-form prediction was asked of a sampler without a closed-form
    /// spectrum.
    NoClosedForm {
        /// The sampler's spec.
        sampler: String,
    },
    /// An input file could not be read.
    Input {
        /// The file.
        path: String,
        /// What went wrong, with the line number where there is one.
        message: String,
    },
    /// Results could not be written.
    Output {
        /// The file or folder.
        path: String,
        /// What went wrong.
        message: String,
    },
}

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub fn param(param: Param, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        Error::InvalidParameter {
            param,
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// For an [`Error::Input`], adds which parameter named the file
    /// (`integrand key image:path`); other errors are returned unchanged.
    pub fn in_key(self, key: &str) -> Self {
        match self {
            Error::Input { path, message } => Error::Input {
                path,
                message: format!("{message} (given as {key})"),
            },
            other => other,
        }
    }

    /// The one line the CLI prints after `mcvar: error: ` (and the Python
    /// package raises): [`cli_message`].
    pub fn message(&self) -> String {
        cli_message(self)
    }

    /// The process exit code the CLI uses for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Output { .. } => 1,
            _ => 2,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidParameter {
                param,
                value,
                allowed,
            } => {
                write!(f, "invalid {param} = {}: {allowed}", value_excerpt(value))
            }
            Error::NoClosedForm { sampler } => write!(
                f,
                "invalid {} = closed-form: {sampler} has no closed-form spectrum; use measured or auto",
                Param::Predict
            ),
            Error::Input { path, message } => {
                write!(f, "cannot read {}: {message}", excerpt_to(path, PATH_CHARS))
            }
            Error::Output { path, message } => write!(f, "cannot write {path}: {message}"),
        }
    }
}

impl std::error::Error for Error {}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// The most characters of user input an error message echoes.
pub const EXCERPT_CHARS: usize = 40;

/// The most characters of a parameter's value that an error prints (a second
/// line of defence behind [`excerpt`]: values the library formats itself,
/// such as a spec label, may be longer than an excerpt of user text).
pub const VALUE_CHARS: usize = 80;

/// The most characters of an input's path that an error prints.
pub const PATH_CHARS: usize = 200;

/// A value as an error prints it: at most [`VALUE_CHARS`] characters.
pub fn value_excerpt(value: &str) -> String {
    excerpt_to(value, VALUE_CHARS)
}

/// `text` as an error message may echo it: whole when it has at most
/// [`EXCERPT_CHARS`] characters, else its first [`EXCERPT_CHARS`] and `…`.
/// Control characters (a NUL-filled line, an escape sequence) print as `�`
/// and tabs as spaces, so that no input can garble the terminal or the
/// one-line format.
pub fn excerpt(text: &str) -> String {
    excerpt_to(text, EXCERPT_CHARS)
}

/// [`excerpt`] with a cap of `max` characters (for messages that are not
/// user input, such as a decoder's own error).
pub fn excerpt_to(text: &str, max: usize) -> String {
    let mut out: String = text
        .chars()
        .take(max)
        .map(|c| match c {
            '\t' => ' ',
            c if c.is_control() => '\u{fffd}',
            c => c,
        })
        .collect();
    if text.chars().nth(max).is_some() {
        out.push('…');
    }
    out
}

/// The flag that sets `param`, or `None` for a parameter the user does not
/// set by a flag of its own (a spec and its keys, a value read from a file):
/// those print as the library names them.
pub fn flag(param: &Param) -> Option<&'static str> {
    Some(match param {
        Param::N => "--n",
        Param::Dim => "--dim",
        Param::Trials => "--trials",
        Param::Realizations => "--realizations",
        Param::SpectrumRealizations => "--spectrum-realizations",
        Param::MaxFreq => "--max-freq",
        Param::Tolerance => "--tolerance",
        Param::Lmax => "--lmax",
        Param::Input => "--input",
        Param::Width => "--width",
        Param::Height => "--height",
        Param::Pool => "--pool",
        Param::Radius => "--radius",
        Param::ReferenceRays => "--reference-rays",
        Param::Predict => "--predict",
        Param::Domain => "--domain",
        Param::Sampler
        | Param::Integrand
        | Param::SamplerKey { .. }
        | Param::IntegrandKey { .. }
        | Param::SamplerName(_)
        | Param::ImageSize
        | Param::PixelValue
        | Param::AngularPower
        | Param::Spectrum
        | Param::SpectrumPoint
        | Param::BoundFamily
        | Param::Other(_) => return None,
    })
}

/// The one-line message for `e`: the library's, with each parameter named by
/// the flag that sets it.
pub fn cli_message(e: &Error) -> String {
    match e {
        Error::InvalidParameter {
            param,
            value,
            allowed,
        } => match flag(param) {
            Some(f) => format!(
                "invalid {f} = {}: {allowed}",
                crate::error::value_excerpt(value)
            ),
            None => e.to_string(),
        },
        Error::NoClosedForm { sampler } => format!(
            "invalid --predict = closed-form: {sampler} has no closed-form spectrum; use --predict measured or auto"
        ),
        Error::Input { .. } | Error::Output { .. } => e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excerpt_keeps_short_text_and_cuts_long_text() {
        assert_eq!(excerpt("0.1 abc"), "0.1 abc");
        let forty = "x".repeat(40);
        assert_eq!(excerpt(&forty), forty, "40 characters are not cut");
        let long = "é".repeat(1000);
        let e = excerpt(&long);
        assert_eq!(e.chars().count(), 41, "40 characters and the ellipsis");
        assert!(e.ends_with('…'));
        assert_eq!(excerpt("a\0b\n"), "a\u{fffd}b\u{fffd}");
        assert_eq!(excerpt("0.1\tabc"), "0.1 abc");
    }
}
