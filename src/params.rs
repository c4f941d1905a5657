//! Parameter specs written `NAME:key=value,key=value`, e.g. `disk:r=0.3,cx=0.5`.

use crate::error::{Error, Param, Result, excerpt};

/// `x` as a spec label or a message prints it: Rust's shortest round-trip
/// decimal (`0.25`, `60`, `0.5641895835477563`) for 1e-5 ≤ |x| < 1e16 and 0,
/// the exponent form (`1e308`, `1e-320`, `-2.5e17`) outside, so that no
/// value prints as hundreds of digits. Every label of a value in the normal
/// range is byte-identical to `format!("{x}")`.
pub fn num(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// What a spec describes: a sampler or an integrand.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpecKind {
    /// A sampler spec (`--sampler` on the command line).
    Sampler,
    /// An integrand spec (`--integrand` on the command line).
    Integrand,
}

impl SpecKind {
    /// The spec as a whole, as an error's parameter.
    pub fn param(self) -> Param {
        match self {
            SpecKind::Sampler => Param::Sampler,
            SpecKind::Integrand => Param::Integrand,
        }
    }

    /// One key of the spec named `name`, as an error's parameter.
    pub fn key(self, name: &str, key: &str) -> Param {
        match self {
            SpecKind::Sampler => Param::sampler_key(name, key),
            SpecKind::Integrand => Param::integrand_key(name, key),
        }
    }
}

/// A parsed `NAME:key=value,...` spec. Keys are checked by whoever consumes it:
/// [`Spec::finish`] rejects any key that was not read.
#[derive(Debug, Clone)]
pub struct Spec {
    /// What kind of spec this is, for error messages.
    pub kind: SpecKind,
    /// The name before the colon.
    pub name: String,
    entries: Vec<(String, String, bool)>,
}

impl Spec {
    /// Parses `text`; `kind` names the parameter for error messages.
    pub fn parse(kind: SpecKind, text: &str) -> Result<Spec> {
        let (name, rest) = match text.split_once(':') {
            Some((n, r)) => (n.trim(), Some(r)),
            None => (text.trim(), None),
        };
        if name.is_empty() {
            return Err(Error::param(
                kind.param(),
                excerpt(text),
                "a name, optionally followed by :key=value,...",
            ));
        }
        let mut entries = Vec::new();
        if let Some(rest) = rest {
            for item in rest.split(',').filter(|s| !s.trim().is_empty()) {
                let Some((k, v)) = item.split_once('=') else {
                    return Err(Error::param(
                        kind.param(),
                        excerpt(text),
                        format!("`{}` is not key=value", excerpt(item)),
                    ));
                };
                let k = k.trim().to_string();
                if entries
                    .iter()
                    .any(|(e, _, _): &(String, String, bool)| *e == k)
                {
                    return Err(Error::param(
                        kind.param(),
                        excerpt(text),
                        format!("key `{}` is given twice", excerpt(&k)),
                    ));
                }
                entries.push((k, v.trim().to_string(), false));
            }
        }
        Ok(Spec {
            kind,
            name: name.to_string(),
            entries,
        })
    }

    /// A spec with a name and no keys.
    pub fn named(kind: SpecKind, name: &str) -> Spec {
        Spec {
            kind,
            name: name.to_string(),
            entries: Vec::new(),
        }
    }

    /// The value of `key` as a finite f64, or `default`.
    pub fn f64(&mut self, key: &str, default: f64) -> Result<f64> {
        let label = self.kind.key(&self.name, key);
        match self.take(key) {
            None => Ok(default),
            Some(v) => match v.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(Error::param(label, excerpt(&v), "a finite number")),
            },
        }
    }

    /// The value of `key` as a nonempty string, or `default`. Values cannot
    /// contain ',' (the separator of keys); they may contain ':' and '='.
    pub fn string(&mut self, key: &str, default: &str) -> Result<String> {
        let label = self.kind.key(&self.name, key);
        match self.take(key) {
            None => Ok(default.to_string()),
            Some(v) if v.is_empty() => Err(Error::param(label, "\"\"", "a nonempty value")),
            Some(v) => Ok(v),
        }
    }

    /// An integer key from 1 to `max`, or `default` when absent.
    pub fn count(&mut self, key: &str, default: usize, max: usize) -> Result<usize> {
        let text = self.text(key);
        let x = self.f64(key, default as f64)?;
        if x.fract() != 0.0 || x < 1.0 || x > max as f64 {
            return Err(Error::param(
                self.kind.key(&self.name, key),
                excerpt(&text.unwrap_or_default()),
                format!("an integer from 1 to {max}"),
            ));
        }
        Ok(x as usize)
    }

    /// A number key in the open interval (lo, hi), or `default` when absent.
    pub fn within(&mut self, key: &str, default: f64, lo: f64, hi: f64) -> Result<f64> {
        let text = self.text(key);
        let x = self.f64(key, default)?;
        if !(x > lo && x < hi) {
            return Err(Error::param(
                self.kind.key(&self.name, key),
                excerpt(&text.unwrap_or_else(|| num(x))),
                format!("a number with {} < {key} < {}", num(lo), num(hi)),
            ));
        }
        Ok(x)
    }

    /// The text given for `key`, if any, without marking it read: what an
    /// error about the key echoes (the user's text, not a reprint of the
    /// parsed number).
    pub fn text(&self, key: &str) -> Option<String> {
        self.entries
            .iter()
            .find(|(k, _, _)| k == key)
            .map(|(_, v, _)| v.clone())
    }

    fn take(&mut self, key: &str) -> Option<String> {
        self.entries
            .iter_mut()
            .find(|(k, _, _)| k == key)
            .map(|(_, v, used)| {
                *used = true;
                v.clone()
            })
    }

    /// Fails if a key was given that the consumer did not read. `allowed` lists
    /// the keys the consumer knows.
    pub fn finish(&self, allowed: &[&str]) -> Result<()> {
        if let Some((k, v, _)) = self.entries.iter().find(|(_, _, used)| !used) {
            let allowed = if allowed.is_empty() {
                format!("`{}` takes no keys", self.name)
            } else {
                format!(
                    "unknown key `{}`; `{}` takes {}",
                    excerpt(k),
                    self.name,
                    allowed.join(", ")
                )
            };
            return Err(Error::param(
                self.kind.key(&self.name, k),
                excerpt(v),
                allowed,
            ));
        }
        Ok(())
    }
}

/// One key of a sampler's or integrand's spec (`NAME:key=value`), as its
/// descriptor states it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Key {
    /// The key as written in a spec.
    pub name: &'static str,
    /// Its default, as text (the value the key takes when absent).
    pub default: &'static str,
    /// What is allowed, with units where there are any; empty for any number.
    pub allowed: &'static str,
}

impl Key {
    /// `name=default (allowed)`: how `mcvar list` shows a key.
    pub fn describe(&self) -> String {
        if self.allowed.is_empty() {
            format!("{}={}", self.name, self.default)
        } else {
            format!("{}={} ({})", self.name, self.default, self.allowed)
        }
    }
}

/// The names of `keys`, for [`Spec::finish`].
pub fn key_names(keys: &[Key]) -> Vec<&'static str> {
    keys.iter().map(|k| k.name).collect()
}

/// `k=default (allowed), ...` for a list of keys.
pub fn keys_text(keys: &[Key]) -> String {
    keys.iter()
        .map(Key::describe)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_names_and_keys() {
        let mut s = Spec::parse(SpecKind::Integrand, "disk:r=0.3, cx=0.4").unwrap();
        assert_eq!(s.name, "disk");
        assert_eq!(s.f64("r", 0.25).unwrap(), 0.3);
        assert_eq!(s.f64("cy", 0.5).unwrap(), 0.5);
        assert!(s.finish(&["r", "cx", "cy"]).is_err(), "cx was not read");
        assert_eq!(s.f64("cx", 0.5).unwrap(), 0.4);
        assert!(s.finish(&["r", "cx", "cy"]).is_ok());
    }

    #[test]
    fn rejects_malformed_specs() {
        assert!(Spec::parse(SpecKind::Sampler, "").is_err());
        assert!(Spec::parse(SpecKind::Integrand, "disk:r").is_err());
        assert!(Spec::parse(SpecKind::Integrand, "disk:r=1,r=2").is_err());
        let mut s = Spec::parse(SpecKind::Integrand, "disk:r=abc").unwrap();
        assert!(s.f64("r", 0.25).is_err());
        let mut s = Spec::parse(SpecKind::Integrand, "disk:r=inf").unwrap();
        assert!(s.f64("r", 0.25).is_err());
    }

    #[test]
    fn num_prints_normal_values_as_display_and_extremes_in_exponent_form() {
        // The normal range is exactly Rust's Display (the labels the golden
        // snapshots pin); the oracle is the literal text of each value.
        for (x, text) in [
            (0.0, "0"),
            (0.25, "0.25"),
            (60.0, "60"),
            (0.5641895835477563, "0.5641895835477563"),
            (1e-5, "0.00001"),
            (9999999999999998.0, "9999999999999998"),
            (-0.7, "-0.7"),
            (1e16, "1e16"),
            (1e308, "1e308"),
            (1e-320, "1e-320"),
            (-2.5e17, "-2.5e17"),
            (9.99e-6, "9.99e-6"),
            (f64::INFINITY, "inf"),
        ] {
            assert_eq!(num(x), text, "{x:e}");
        }
    }

    #[test]
    fn errors_echo_the_users_text_briefly() {
        let mut s = Spec::parse(SpecKind::Sampler, "bnot:iterations=1e308").unwrap();
        let e = s.count("iterations", 10, 1000).unwrap_err().to_string();
        assert_eq!(
            e,
            "invalid sampler key bnot:iterations = 1e308: an integer from 1 to 1000"
        );
        let mut s = Spec::parse(SpecKind::Sampler, "step:alpha=1e-320").unwrap();
        let e = s.within("alpha", 0.5, 0.1, 1.0).unwrap_err().to_string();
        assert_eq!(
            e,
            "invalid sampler key step:alpha = 1e-320: a number with 0.1 < alpha < 1"
        );
        let long = format!("disk:r={}", "9".repeat(500));
        let mut s = Spec::parse(SpecKind::Integrand, &long).unwrap();
        let e = s.within("r", 0.25, 0.0, 0.5).unwrap_err().to_string();
        assert!(e.len() < 120, "{e}");
        let s = Spec::parse(SpecKind::Integrand, &format!("disk:q={}", "x".repeat(500))).unwrap();
        let e = s.finish(&["r"]).unwrap_err().to_string();
        assert!(e.len() < 120, "{e}");
    }
}
