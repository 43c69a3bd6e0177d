//! Typed parameter sets declared once: [`typed_params!`] turns a list of fields (name, type, default, allowed
//! range, documentation) into the struct, its `Default`, get/set by name with type and range checks, whole-set
//! validation and the field list the binding, the command line and the type stub are generated from. So adding a
//! parameter is one line in one place (`planning/params.rs` for the planners).

use std::fmt;

use crate::CoreError;

/// A parameter value on its way in or out, independent of any front end (the binding maps Python objects to
/// it, the command line parses text into it with [`ParamValue::from_text`]).
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    Bool(bool),
    Int(i128),
    Float(f64),
    Text(String),
    Null,
    /// A value of some other type, by its type's name (always refused, with that name).
    Other(String),
}

impl ParamValue {
    /// The value a command-line word stands for: `none`/`null` → Null, `true`/`false` → Bool, an integer, a
    /// float (`inf` included), else text (a choice's name).
    pub fn from_text(text: &str) -> ParamValue {
        let t = text.trim();
        match t.to_ascii_lowercase().as_str() {
            "none" | "null" => return ParamValue::Null,
            "true" => return ParamValue::Bool(true),
            "false" => return ParamValue::Bool(false),
            _ => {}
        }
        if let Ok(i) = t.parse::<i128>() {
            return ParamValue::Int(i);
        }
        match t.parse::<f64>() {
            Ok(f) => ParamValue::Float(f),
            Err(_) => ParamValue::Text(t.to_string()),
        }
    }

    /// The kind of value, for "must be float, not bool".
    pub fn kind(&self) -> String {
        match self {
            ParamValue::Bool(_) => "bool".into(),
            ParamValue::Int(_) => "int".into(),
            ParamValue::Float(_) => "float".into(),
            ParamValue::Text(_) => "str".into(),
            ParamValue::Null => "None".into(),
            ParamValue::Other(name) => name.clone(),
        }
    }
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Int(i) => write!(f, "{i}"),
            ParamValue::Float(x) => write!(f, "{x}"),
            ParamValue::Text(s) => write!(f, "{s:?}"),
            ParamValue::Null => f.write_str("None"),
            ParamValue::Other(name) => write!(f, "a {name}"),
        }
    }
}

/// Why a value does not fit a field's type.
#[derive(Debug, Clone, PartialEq)]
pub enum ValueIssue {
    WrongType,
    /// An integer beyond what the type holds.
    OutOfRange,
    /// A name that is none of the choices.
    NotAChoice(Vec<&'static str>),
}

/// The interval a numeric parameter must lie in; NaN never does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    pub min: f64,
    pub min_open: bool,
    pub max: f64,
    pub max_open: bool,
}

impl Range {
    /// Anything the type holds.
    pub const ANY: Range = Range { min: f64::NEG_INFINITY, min_open: false, max: f64::INFINITY, max_open: false };

    /// (min, ∞): finite and above `min`.
    pub const fn above(min: f64) -> Range {
        Range { min, min_open: true, max: f64::INFINITY, max_open: true }
    }
    /// [min, ∞): finite and at least `min`.
    pub const fn at_least(min: f64) -> Range {
        Range { min, min_open: false, max: f64::INFINITY, max_open: true }
    }
    /// [min, max].
    pub const fn closed(min: f64, max: f64) -> Range {
        Range { min, min_open: false, max, max_open: false }
    }
    /// [min, max).
    pub const fn half_open(min: f64, max: f64) -> Range {
        Range { min, min_open: false, max, max_open: true }
    }
    /// The same, with the upper end closed (so `[0, inf]` admits infinity: "no limit").
    pub const fn upper_closed(self) -> Range {
        Range { max_open: false, ..self }
    }

    pub fn contains(&self, x: f64) -> bool {
        let above = if self.min_open { x > self.min } else { x >= self.min };
        let below = if self.max_open { x < self.max } else { x <= self.max };
        above && below
    }

    /// The range as integers, with the unbounded ends replaced by the type's limits.
    pub fn describe_int(&self, type_min: i128, type_max: i128) -> String {
        let lo = if self.min.is_finite() {
            let m = self.min.ceil() as i128;
            if self.min_open && (m as f64) == self.min {
                m + 1
            } else {
                m
            }
        } else {
            type_min
        };
        let hi = if self.max.is_finite() {
            let m = self.max.floor() as i128;
            if self.max_open && (m as f64) == self.max {
                m - 1
            } else {
                m
            }
        } else {
            type_max
        };
        format!("[{}, {}]", lo.max(type_min), hi.min(type_max))
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let end = |x: f64| {
            if x == f64::INFINITY {
                "inf".to_string()
            } else if x == f64::NEG_INFINITY {
                "-inf".to_string()
            } else {
                format!("{x}")
            }
        };
        write!(
            f,
            "{}{}, {}{}",
            if self.min_open { '(' } else { '[' },
            end(self.min),
            end(self.max),
            if self.max_open { ')' } else { ']' }
        )
    }
}

/// What a parameter's Rust type brings: conversion from and to [`ParamValue`] and its number for the range
/// check.
pub trait ParamType: Sized {
    /// The type as the Python stub and messages name it.
    const TYPE_NAME: &'static str;
    fn from_value(value: &ParamValue) -> Result<Self, ValueIssue>;
    fn to_value(&self) -> ParamValue;
    /// The number the range applies to (None: no range check, e.g. a choice or an absent optional value).
    fn number(&self) -> Option<f64> {
        None
    }
    /// The allowed values in words.
    fn allowed(range: &Range) -> String {
        let choices = Self::choices();
        if choices.is_empty() {
            range.to_string()
        } else {
            choices.join(", ")
        }
    }
    /// The names a choice takes (empty for numbers).
    fn choices() -> Vec<&'static str> {
        Vec::new()
    }
}

fn float_of(value: &ParamValue) -> Result<f64, ValueIssue> {
    match value {
        ParamValue::Float(x) => Ok(*x),
        // An integer in a float field is a float (an exact one up to 2^53, which no parameter comes near).
        ParamValue::Int(i) => Ok(*i as f64),
        _ => Err(ValueIssue::WrongType),
    }
}

impl ParamType for f64 {
    const TYPE_NAME: &'static str = "float";
    fn from_value(value: &ParamValue) -> Result<Self, ValueIssue> {
        float_of(value)
    }
    fn to_value(&self) -> ParamValue {
        ParamValue::Float(*self)
    }
    fn number(&self) -> Option<f64> {
        Some(*self)
    }
}

impl ParamType for Option<f64> {
    const TYPE_NAME: &'static str = "float | None";
    fn from_value(value: &ParamValue) -> Result<Self, ValueIssue> {
        match value {
            ParamValue::Null => Ok(None),
            other => float_of(other).map(Some),
        }
    }
    fn to_value(&self) -> ParamValue {
        self.map_or(ParamValue::Null, ParamValue::Float)
    }
    fn number(&self) -> Option<f64> {
        *self
    }
    fn allowed(range: &Range) -> String {
        format!("{range} or None")
    }
}

impl ParamType for bool {
    const TYPE_NAME: &'static str = "bool";
    fn from_value(value: &ParamValue) -> Result<Self, ValueIssue> {
        match value {
            ParamValue::Bool(b) => Ok(*b),
            _ => Err(ValueIssue::WrongType),
        }
    }
    fn to_value(&self) -> ParamValue {
        ParamValue::Bool(*self)
    }
    fn allowed(_range: &Range) -> String {
        "true, false".into()
    }
}

macro_rules! int_param {
    ($($t:ty),+) => {$(
        impl ParamType for $t {
            const TYPE_NAME: &'static str = "int";
            fn from_value(value: &ParamValue) -> Result<Self, ValueIssue> {
                match value {
                    ParamValue::Int(i) => <$t>::try_from(*i).map_err(|_| ValueIssue::OutOfRange),
                    _ => Err(ValueIssue::WrongType),
                }
            }
            fn to_value(&self) -> ParamValue {
                ParamValue::Int(*self as i128)
            }
            fn number(&self) -> Option<f64> {
                Some(*self as f64)
            }
            fn allowed(range: &Range) -> String {
                range.describe_int(<$t>::MIN as i128, <$t>::MAX as i128)
            }
        }
    )+};
}
int_param!(u32, u64, usize);

/// One field of a parameter set, as the front ends describe it.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    pub name: &'static str,
    /// `float`, `int`, `float | None` or a choice type's name (`Algorithm`).
    pub type_name: &'static str,
    pub default: ParamValue,
    /// The allowed values in words: `(0, inf)`, `[2, 2147483647]`, `rrt, rrt-path, trrt, trrt-path`.
    pub allowed: String,
    /// A choice's names (empty for numbers).
    pub choices: Vec<&'static str>,
    /// The field's documentation (its doc comment, lines joined by spaces).
    pub doc: String,
}

/// `value` as a `T` for field `name`, checked against `range`.
pub fn convert<T: ParamType>(
    what: &'static str,
    name: &'static str,
    value: &ParamValue,
    range: &Range,
) -> Result<T, CoreError> {
    let out = T::from_value(value).map_err(|issue| match issue {
        ValueIssue::WrongType => CoreError::ParameterType { what, name, expected: T::TYPE_NAME, got: value.kind() },
        ValueIssue::OutOfRange => {
            CoreError::ParameterRange { what, name, value: value.to_string(), allowed: T::allowed(range) }
        }
        ValueIssue::NotAChoice(choices) => {
            CoreError::ParameterChoice { what, name, value: value.to_string(), choices: choices.join(", ") }
        }
    })?;
    check(what, name, &out, range)?;
    Ok(out)
}

/// A field's value against its range.
pub fn check<T: ParamType>(what: &'static str, name: &'static str, value: &T, range: &Range) -> Result<(), CoreError> {
    match value.number() {
        Some(x) if !range.contains(x) => Err(CoreError::ParameterRange {
            what,
            name,
            value: value.to_value().to_string(),
            allowed: T::allowed(range),
        }),
        _ => Ok(()),
    }
}

/// The doc comment's lines as one paragraph.
pub fn join_doc(doc: &str) -> String {
    doc.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(" ")
}

/// Declares a parameter set:
///
/// ```ignore
/// typed_params! {
///     /// What the set is.
///     pub struct Name("what one field is called in messages") {
///         /// Documentation of the field.
///         field: f64 = 0.25, Range::above(0.0);
///     }
/// }
/// ```
///
/// gives `pub struct Name` with public fields, `Default`, `Name::fields()`, `get(name)`, `set(name, value)`
/// (type and range checked), `set_text(name, text)`, `values()` and `validate()`.
macro_rules! typed_params {
    (
        $(#[doc = $doc:literal])*
        pub struct $name:ident($what:literal) {
            $( $(#[doc = $fdoc:literal])+ $field:ident : $ty:ty = $default:expr, $range:expr; )+
        }
    ) => {
        $(#[doc = $doc])*
        #[derive(Debug, Clone, PartialEq)]
        pub struct $name {
            $( $(#[doc = $fdoc])+ pub $field: $ty, )+
        }

        impl Default for $name {
            fn default() -> Self {
                $name { $( $field: $default, )+ }
            }
        }

        impl $name {
            /// What one field is called in messages ("planner parameter").
            pub const WHAT: &'static str = $what;

            /// Every field's name, in declaration order.
            pub const NAMES: &'static [&'static str] = &[$(stringify!($field)),+];

            /// Every field: name, type, default, allowed values, documentation.
            pub fn fields() -> Vec<$crate::params::Field> {
                use $crate::params::ParamType;
                let defaults = Self::default();
                vec![$(
                    $crate::params::Field {
                        name: stringify!($field),
                        type_name: <$ty as ParamType>::TYPE_NAME,
                        default: defaults.$field.to_value(),
                        allowed: <$ty as ParamType>::allowed(&$range),
                        choices: <$ty as ParamType>::choices(),
                        doc: $crate::params::join_doc(concat!($($fdoc, "\n"),+)),
                    },
                )+]
            }

            fn unknown(name: &str) -> $crate::CoreError {
                $crate::CoreError::UnknownParameter { what: $what, name: name.to_string(), known: Self::NAMES.join(", ") }
            }

            /// The value of field `name`.
            pub fn get(&self, name: &str) -> Result<$crate::params::ParamValue, $crate::CoreError> {
                use $crate::params::ParamType;
                match name {
                    $( stringify!($field) => Ok(self.$field.to_value()), )+
                    _ => Err(Self::unknown(name)),
                }
            }

            /// Every field's value, in declaration order.
            pub fn values(&self) -> Vec<(&'static str, $crate::params::ParamValue)> {
                use $crate::params::ParamType;
                vec![$( (stringify!($field), self.$field.to_value()), )+]
            }

            /// Sets field `name`, refusing an unknown name, a value of the wrong type or one out of range.
            pub fn set(&mut self, name: &str, value: &$crate::params::ParamValue) -> Result<(), $crate::CoreError> {
                match name {
                    $( stringify!($field) => {
                        self.$field = $crate::params::convert::<$ty>($what, stringify!($field), value, &$range)?;
                        Ok(())
                    } )+
                    _ => Err(Self::unknown(name)),
                }
            }

            /// Sets field `name` from a command-line word ([`ParamValue::from_text`]).
            pub fn set_text(&mut self, name: &str, text: &str) -> Result<(), $crate::CoreError> {
                self.set(name, &$crate::params::ParamValue::from_text(text))
            }

            /// Checks every field against its range (a set built field by field in Rust skips `set`).
            pub fn validate(&self) -> Result<(), $crate::CoreError> {
                $( $crate::params::check($what, stringify!($field), &self.$field, &$range)?; )+
                Ok(())
            }
        }
    };
}

pub(crate) use typed_params;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_words() {
        assert_eq!(ParamValue::from_text("0.2"), ParamValue::Float(0.2));
        assert_eq!(ParamValue::from_text(" 7 "), ParamValue::Int(7));
        assert_eq!(ParamValue::from_text("None"), ParamValue::Null);
        assert_eq!(ParamValue::from_text("true"), ParamValue::Bool(true));
        assert_eq!(ParamValue::from_text("inf"), ParamValue::Float(f64::INFINITY));
        assert_eq!(ParamValue::from_text("rrt-path"), ParamValue::Text("rrt-path".into()));
    }

    #[test]
    fn ranges() {
        assert!(Range::above(0.0).contains(1e-9) && !Range::above(0.0).contains(0.0));
        assert!(!Range::above(0.0).contains(f64::INFINITY) && !Range::above(0.0).contains(f64::NAN));
        assert!(Range::at_least(0.0).upper_closed().contains(f64::INFINITY));
        assert!(!Range::half_open(0.0, 1.0).contains(1.0));
        assert_eq!(Range::half_open(0.0, 1.0).to_string(), "[0, 1)");
        assert_eq!(Range::above(1.0).to_string(), "(1, inf)");
        assert_eq!(Range::at_least(1.0).describe_int(0, 99), "[1, 99]");
        assert_eq!(Range::above(1.0).describe_int(0, 99), "[2, 99]");
        assert_eq!(Range::ANY.describe_int(0, u64::MAX as i128), "[0, 18446744073709551615]");
    }

    #[test]
    fn conversions() {
        assert_eq!(convert::<f64>("p", "x", &ParamValue::Int(2), &Range::ANY), Ok(2.0));
        assert!(matches!(
            convert::<f64>("p", "x", &ParamValue::Bool(true), &Range::ANY),
            Err(CoreError::ParameterType { name: "x", .. })
        ));
        assert!(matches!(
            convert::<u32>("p", "x", &ParamValue::Float(2.0), &Range::ANY),
            Err(CoreError::ParameterType { .. })
        ));
        let err = convert::<u32>("p", "x", &ParamValue::Int(-1), &Range::ANY).unwrap_err();
        assert_eq!(err.to_string(), "p x = -1 is out of range: allowed [0, 4294967295]");
        assert_eq!(convert::<Option<f64>>("p", "x", &ParamValue::Null, &Range::above(0.0)), Ok(None));
        let err = convert::<Option<f64>>("p", "x", &ParamValue::Float(-1.0), &Range::above(0.0)).unwrap_err();
        assert_eq!(err.to_string(), "p x = -1 is out of range: allowed (0, inf) or None");
    }
}
