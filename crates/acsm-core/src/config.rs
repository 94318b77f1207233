//! The one error every configuration check returns: the key (as the TOML file spells it), the
//! value found and what was expected. Checks run once, before anything moves.

use core::fmt;

/// A setting out of its range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConfigError {
    /// The key as written in the config file, e.g. `law.step_mm`.
    pub key: &'static str,
    /// The value found (integers and booleans as numbers).
    pub value: f64,
    /// The allowed range or set, e.g. `a finite number in (0, 100] mm`.
    pub expected: &'static str,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {}: expected {}",
            self.key, self.value, self.expected
        )
    }
}

impl core::error::Error for ConfigError {}

/// One setting and the closed range it must lie in: `(key, value, lo, hi, expected)`. NaN
/// lies in no range, so every check also refuses it; `inf` only where `hi` is.
pub type Ranged = (&'static str, f64, f64, f64, &'static str);

impl ConfigError {
    /// The first of `items` outside its range, as an error.
    pub fn ranges(items: &[Ranged]) -> Result<(), Self> {
        for &(key, value, lo, hi, expected) in items {
            Self::check(key, value, expected, |v| v >= lo && v <= hi)?;
        }
        Ok(())
    }

    /// `Ok` when `ok` holds for `value`, else the error for `key`.
    pub fn check(
        key: &'static str,
        value: f64,
        expected: &'static str,
        ok: impl FnOnce(f64) -> bool,
    ) -> Result<(), Self> {
        if ok(value) {
            Ok(())
        } else {
            Err(Self {
                key,
                value,
                expected,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_refuse_nan_and_name_the_first_key_outside() {
        let items: [Ranged; 2] = [
            ("a.x", 1.0, 0.0, 2.0, "0 to 2"),
            ("a.y", f64::NAN, 0.0, f64::INFINITY, "at least 0"),
        ];
        let e = ConfigError::ranges(&items).unwrap_err();
        assert_eq!((e.key, e.expected), ("a.y", "at least 0"));
        assert!(ConfigError::ranges(&[("a.z", f64::INFINITY, 0.0, f64::INFINITY, "")]).is_ok());
        assert!(ConfigError::ranges(&[("a.z", f64::INFINITY, 0.0, 1e6, "")]).is_err());
    }
}
