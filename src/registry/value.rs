//! Parameter values as graphs, descriptors, presets and sidecars write them.

use serde::{Deserialize, Serialize};
use std::fmt;

/// A parameter value as written in a graph or a descriptor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ParamValue {
    Bool(bool),
    Number(f64),
    Vector(Vec<f64>),
    Text(String),
}

impl ParamValue {
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            ParamValue::Number(v) => Some(*v),
            ParamValue::Bool(b) => Some(if *b { 1.0 } else { 0.0 }),
            _ => None,
        }
    }
}

impl ParamValue {
    /// The value with subnormal numbers of the 32-bit float range flushed to zero, as GPUs
    /// flush them: the compiler's conditions (`sigma == 0`) then see the value the shader
    /// gets, and a kind never divides by a number that is zero on the GPU but not in its
    /// identity test.
    pub fn flushed(&self) -> ParamValue {
        let flush = |x: f64| {
            if x != 0.0 && x.abs() < f64::from(f32::MIN_POSITIVE) {
                0.0
            } else {
                x
            }
        };
        match self {
            ParamValue::Number(x) => ParamValue::Number(flush(*x)),
            ParamValue::Vector(xs) => ParamValue::Vector(xs.iter().map(|x| flush(*x)).collect()),
            other => other.clone(),
        }
    }
}

/// A number as messages show it: huge and tiny magnitudes in exponent form (`1e300`, not
/// 301 digits).
fn number(v: f64) -> String {
    let a = v.abs();
    if a.is_finite() && a != 0.0 && !(1e-6..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Number(v) => write!(f, "{}", number(*v)),
            ParamValue::Vector(v) => {
                let parts: Vec<String> = v.iter().map(|x| number(*x)).collect();
                write!(f, "({})", parts.join(", "))
            }
            ParamValue::Text(s) => write!(f, "{s:?}"),
        }
    }
}
