//! Every option declared once: the kind of value it takes and its range,
//! the name of its value in help, what it does, and the commands that take
//! it.
//!
//! The front ends are built from these declarations: the command line
//! writes each flag's help and value name from [`Declaration`] and its
//! default from [`super::default_text`] (each stated once), and reads its
//! numbers with [`parse_count`] and [`parse_number`]; the Python package
//! range-checks its keywords with [`check_count`] and [`check_number`] and
//! lists the declarations as `rlsp.options()`. A test of each front end
//! compares its flags and keywords with [`Command::options`]. The range
//! declared here is the option's static range; rules between options
//! (a burn-in below the samples, a weight at least 0 for a penalty) stay
//! in the `resolve` methods.

mod command;
mod table;
#[cfg(test)]
mod tests;

pub use command::Command;
pub use table::{flag, ALGORITHMS, ANSWERS, DECLARATIONS, FLAGS};

use crate::error::{invalid, Result};
use crate::Opt;

/// The kind of value an option takes.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    /// A whole number in `min..=max`.
    Count {
        /// The least value.
        min: u64,
        /// The greatest value.
        max: u64,
    },
    /// A finite real number in a range.
    Number(Range),
    /// One of a named choice's values.
    Choice(fn() -> Vec<&'static str>),
    /// Text in its own syntax (a theta, a risk, a memory size, a path).
    Text,
    /// On or off: given or not (a flag without a value; `True` in Python).
    Switch,
}

/// The static range of a real-valued option.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// Any finite number.
    Finite,
    /// Finite and strictly positive.
    Positive,
    /// Finite and at least 0.
    NonNegative,
    /// Strictly between two bounds.
    Open(f64, f64),
    /// Above the first bound, at most the second.
    LeftOpen(f64, f64),
}

impl Range {
    /// Whether `v` lies in the range.
    pub(crate) fn contains(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Range::Finite => true,
                Range::Positive => v > 0.0,
                Range::NonNegative => v >= 0.0,
                Range::Open(lo, hi) => v > lo && v < hi,
                Range::LeftOpen(lo, hi) => v > lo && v <= hi,
            }
    }

    /// The range in words, as an error completes "must be ...".
    pub(crate) fn words(self) -> String {
        match self {
            Range::Finite => "finite".into(),
            Range::Positive => "positive and finite".into(),
            Range::NonNegative => "at least 0 and finite".into(),
            Range::Open(lo, hi) => format!("strictly between {lo} and {hi}"),
            Range::LeftOpen(lo, hi) => format!("in ({lo}, {hi}]"),
        }
    }
}

/// One option as the front ends present it.
#[derive(Clone, Copy, Debug)]
pub struct Declaration {
    /// The option.
    pub opt: Opt,
    /// Its kind of value and static range.
    pub kind: Kind,
    /// The name of its value in help (`N`, `STD`, `V1,..|NAME=V,..`).
    pub value_name: &'static str,
    /// What it does, in one or two sentences (no default: that is
    /// [`super::default_text`]'s).
    pub help: &'static str,
}

/// The declaration of `opt`.
pub fn declaration(opt: Opt) -> &'static Declaration {
    let i = Opt::ALL
        .iter()
        .position(|&o| o == opt)
        .expect("every option is in Opt::ALL");
    &DECLARATIONS[i]
}

/// What `opt` takes, in words, as an error completes "must be ...".
pub fn expected(opt: Opt) -> String {
    match declaration(opt).kind {
        Kind::Count { min, max } => count_words(min, max.min(usize::MAX as u64)),
        Kind::Number(r) => r.words(),
        Kind::Choice(names) => format!("one of {}", names().join(", ")),
        Kind::Text => declaration(opt).value_name.to_string(),
        Kind::Switch => "given or not".to_string(),
    }
}

/// A whole number given for `opt` (any integer, negative or beyond 64
/// bits included), checked against its declared range.
///
/// # Errors
/// [`crate::CoreError::BadOption`] naming `opt` outside the range.
pub fn check_count(opt: Opt, value: i128) -> Result<usize> {
    let Kind::Count { min, max } = declaration(opt).kind else {
        return Err(invalid(opt, "not a whole number", value).into());
    };
    let max = max.min(usize::MAX as u64);
    if value < i128::from(min) || value > i128::from(max) {
        return Err(invalid(opt, count_words(min, max), value).into());
    }
    Ok(value as usize)
}

/// A real number given for `opt`, checked against its declared range.
///
/// # Errors
/// [`crate::CoreError::BadOption`] naming `opt` outside the range.
pub fn check_number(opt: Opt, value: f64) -> Result<f64> {
    let Kind::Number(range) = declaration(opt).kind else {
        return Err(invalid(opt, "not a number", value).into());
    };
    match range.contains(value) {
        true => Ok(value),
        false => Err(invalid(opt, range.words(), value).into()),
    }
}

/// As [`check_count`], for the written number (a flag's value).
///
/// # Errors
/// [`crate::CoreError::BadOption`] naming `opt` for text that is not a
/// whole number or one outside the range.
pub fn parse_count(opt: Opt, text: &str) -> Result<usize> {
    let t = text.trim();
    let Kind::Count { min, max } = declaration(opt).kind else {
        return Err(invalid(opt, "not a whole number", format!("`{text}`")).into());
    };
    let words = count_words(min, max.min(usize::MAX as u64));
    match t.parse::<i128>() {
        Ok(v) => check_count(opt, v),
        // Digits beyond i128 are out of every range; anything else is not
        // a number.
        Err(_)
            if !t.is_empty()
                && t.trim_start_matches(['-', '+'])
                    .bytes()
                    .all(|b| b.is_ascii_digit()) =>
        {
            Err(invalid(opt, words, t).into())
        }
        Err(_) => Err(invalid(opt, words, shown(text)).into()),
    }
}

/// As [`check_number`], for the written number (a flag's value).
///
/// # Errors
/// [`crate::CoreError::BadOption`] naming `opt` for text that is not a
/// number or one outside the range.
pub fn parse_number(opt: Opt, text: &str) -> Result<f64> {
    match text.trim().parse::<f64>() {
        Ok(v) => check_number(opt, v),
        Err(_) => {
            let words = match declaration(opt).kind {
                Kind::Number(r) => r.words(),
                _ => "a number".into(),
            };
            Err(invalid(opt, format!("a number ({words})"), shown(text)).into())
        }
    }
}

/// Text as an error shows what was given: in backticks, or "nothing".
fn shown(text: &str) -> String {
    match text.trim().is_empty() {
        true => "nothing".into(),
        false => format!("`{text}`"),
    }
}

fn count_words(min: u64, max: u64) -> String {
    let unbounded = max >= usize::MAX as u64;
    match (min, unbounded) {
        (0, true) => "a non-negative whole number below 2**64".into(),
        (0, false) => format!("a non-negative whole number at most {max}"),
        (lo, true) => format!("a whole number at least {lo}"),
        (lo, false) => format!("a whole number between {lo} and {max}"),
    }
}
