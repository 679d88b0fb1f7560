//! Numbers in messages, short: an `f64`'s `Display` of 1e308 has 309
//! digits, of 1e-300 302; a message shows `1e308` and `1e-300` instead, the
//! shortest form that reads back to the same value. [`Short`] formats one
//! number so; [`short_numbers`] rewrites the numbers of a finished message
//! (what the front ends do to every message they print, whoever wrote it).

use core::fmt;

/// Longest decimal form a message keeps as it is, characters.
const LONGEST: usize = 20;

/// `x` as `Display` formats it (with the formatter's precision, if any),
/// or in scientific notation (`1e308`) when that would take more than 20
/// characters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Short(pub f64);

impl fmt::Display for Short {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let plain = match f.precision() {
            Some(p) => format!("{x:.p$}"),
            None => format!("{x}"),
        };
        if plain.len() > LONGEST {
            write!(f, "{x:e}")
        } else {
            f.write_str(&plain)
        }
    }
}

/// `text` with every decimal number longer than 20 characters in
/// scientific notation (`1e308`); shorter numbers, and everything else, as
/// they are.
pub fn short_numbers(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find(|c: char| c.is_ascii_digit()) {
        let (before, from) = rest.split_at(start);
        let len = from
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(from.len());
        let (number, after) = from.split_at(len);
        out.push_str(before);
        match number.parse::<f64>() {
            Ok(x) if number.len() > LONGEST => out.push_str(&format!("{x:e}")),
            _ => out.push_str(number),
        }
        rest = after;
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::{Short, short_numbers};

    #[test]
    fn long_numbers_become_scientific_and_short_ones_stay() {
        let huge = format!("{}", 1e308_f64);
        assert_eq!(short_numbers(&huge), "1e308");
        assert_eq!(short_numbers(&format!("-{} Hz", 1e-300_f64)), "-1e-300 Hz");
        assert_eq!(short_numbers("0.05 s, mission[2]"), "0.05 s, mission[2]");
        assert_eq!(
            short_numbers("12345678901234567890123"),
            "1.2345678901234568e22"
        );
    }

    #[test]
    fn short_keeps_the_precision_of_ordinary_numbers() {
        assert_eq!(format!("{:.1}", Short(12.345)), "12.3");
        assert_eq!(format!("{}", Short(0.001)), "0.001");
        assert_eq!(format!("{:.1}", Short(2e60)), "2e60");
        assert_eq!(format!("{}", Short(1e-308)), "1e-308");
        assert_eq!(format!("{:.3}", Short(f64::INFINITY)), "inf");
    }
}
