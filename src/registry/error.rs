//! Why a node kind, a parameter value or a condition is refused, as values: each names the
//! descriptor file, the kind and (where the source has one) the line and column, so a front end
//! can point at what failed without reading it back out of the message.

use super::{ParamType, ParamValue, ShaderDiagnostic};
use crate::files::PathError;
use std::sync::Arc;

/// Why a kind (or the shader library) failed to load. `file` is the descriptor, relative to the
/// project; the messages are the ones users read in the editor's log and `atelier check`.
#[derive(Debug, Clone, thiserror::Error)]
pub enum RegistryError {
    /// A descriptor problem said in words only.
    #[error("{file}: {message}")]
    Descriptor { file: String, message: String },
    #[error("{file}: cannot read: {source}")]
    Unreadable {
        file: String,
        source: Arc<std::io::Error>,
    },
    #[error("{file}: {line}:{col}: malformed descriptor: {code}")]
    Malformed {
        file: String,
        line: usize,
        col: usize,
        code: ron::Error,
    },
    /// What validation found wrong with a descriptor that parsed.
    #[error("{file}: kind `{kind}`: {problem}")]
    Invalid {
        file: String,
        kind: String,
        problem: String,
    },
    #[error("{file}: the descriptor was deleted; its kind keeps its last good version")]
    Deleted { file: String, kind: String },
    #[error("{file}: kind `{kind}` is already defined by {defined_by}")]
    Duplicate {
        file: String,
        kind: String,
        defined_by: String,
    },
    #[error("{file}: shader path {source}")]
    ShaderPath {
        file: String,
        kind: String,
        source: PathError,
    },
    #[error("{file}: kind `{kind}`: shader file shaders/{shader} does not exist")]
    MissingShader {
        file: String,
        kind: String,
        shader: String,
    },
    #[error("{file}: shaders/{shader}: cannot read shader: {source}")]
    UnreadableShader {
        file: String,
        kind: String,
        shader: String,
        source: Arc<std::io::Error>,
    },
    /// A WGSL problem, at its file, line and column (a `shaders/lib` module's or a kind's).
    #[error("{0}")]
    Shader(ShaderDiagnostic),
    #[error("{descriptor} and {shader} disagree: {message}")]
    Mismatch {
        descriptor: String,
        shader: String,
        kind: String,
        message: String,
    },
}

impl RegistryError {
    /// The file the error is about: the descriptor, or the WGSL file of a shader problem.
    pub fn file(&self) -> &str {
        match self {
            RegistryError::Descriptor { file, .. }
            | RegistryError::Unreadable { file, .. }
            | RegistryError::Malformed { file, .. }
            | RegistryError::Invalid { file, .. }
            | RegistryError::Deleted { file, .. }
            | RegistryError::Duplicate { file, .. }
            | RegistryError::ShaderPath { file, .. }
            | RegistryError::MissingShader { file, .. }
            | RegistryError::UnreadableShader { file, .. } => file,
            RegistryError::Shader(d) => &d.file,
            RegistryError::Mismatch { descriptor, .. } => descriptor,
        }
    }

    /// The kind the error names, where the descriptor was read far enough to know it (a WGSL
    /// error names a file, which several kinds may use).
    pub fn kind(&self) -> Option<&str> {
        match self {
            RegistryError::Invalid { kind, .. }
            | RegistryError::Deleted { kind, .. }
            | RegistryError::Duplicate { kind, .. }
            | RegistryError::ShaderPath { kind, .. }
            | RegistryError::MissingShader { kind, .. }
            | RegistryError::UnreadableShader { kind, .. }
            | RegistryError::Mismatch { kind, .. } => Some(kind),
            RegistryError::Descriptor { .. }
            | RegistryError::Unreadable { .. }
            | RegistryError::Malformed { .. }
            | RegistryError::Shader(_) => None,
        }
    }
}

/// Why a parameter value does not fit its descriptor.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    #[error("value {value} does not fit a {ty:?} parameter")]
    WrongType {
        param: String,
        ty: ParamType,
        value: ParamValue,
    },
    #[error("value {value} is not a finite number")]
    NotFinite { param: String, value: ParamValue },
    #[error("enum value {index} is not an index into options {options:?}")]
    NotAnOption {
        param: String,
        index: f64,
        options: Vec<String>,
    },
    /// Finite as written but infinite as the 32-bit float every shader reads.
    #[error("value {value} overflows the 32-bit float the shader reads (magnitude at most {max:e})", max = f32::MAX)]
    Overflow { param: String, value: ParamValue },
    /// A vector with another number of components than its type takes.
    #[error("a {ty:?} parameter takes {} numbers; value {value} has {}", expected_len(*.ty), vector_len(.value))]
    WrongLength {
        param: String,
        ty: ParamType,
        value: ParamValue,
    },
    /// Outside the descriptor's `range`: the range is what the kind's shader is written for
    /// (a negative blur extent divides by zero).
    #[error("value {} is outside its range ({lo}, {hi})", ParamValue::Number(*.value))]
    OutOfRange {
        param: String,
        value: f64,
        lo: f64,
        hi: f64,
    },
}

/// The number of components a vector parameter type takes, in words.
fn expected_len(ty: ParamType) -> &'static str {
    match ty {
        ParamType::Color => "3 or 4",
        ParamType::Vec2 => "2",
        _ => "no",
    }
}

fn vector_len(v: &ParamValue) -> usize {
    match v {
        ParamValue::Vector(xs) => xs.len(),
        _ => 1,
    }
}

impl ParamError {
    /// The parameter whose value was refused.
    pub fn param(&self) -> &str {
        match self {
            ParamError::WrongType { param, .. }
            | ParamError::NotFinite { param, .. }
            | ParamError::NotAnOption { param, .. }
            | ParamError::Overflow { param, .. }
            | ParamError::WrongLength { param, .. }
            | ParamError::OutOfRange { param, .. } => param,
        }
    }
}
