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

impl ConfigError {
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
