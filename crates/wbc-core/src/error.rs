//! Errors raised while building a model: each names the element at fault.

use thiserror::Error;

/// Why a robot description could not become a [`crate::Model`].
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    #[error("cannot read URDF file '{path}': {reason}")]
    Unreadable { path: String, reason: String },
    #[error("URDF XML error: {0}")]
    Xml(String),
    #[error("joint '{joint}': unknown joint type '{kind}'")]
    UnknownJointType { joint: String, kind: String },
    #[error("joint '{joint}': joint type '{kind}' is not supported (revolute, continuous, prismatic and fixed are)")]
    UnsupportedJointType { joint: String, kind: String },
    #[error("joint '{joint}': parent link '{link}' does not exist")]
    MissingParent { joint: String, link: String },
    #[error("joint '{joint}': child link '{link}' does not exist")]
    MissingChild { joint: String, link: String },
    #[error("link '{link}' is the child of two joints ('{first}' and '{second}')")]
    SeveralParents {
        link: String,
        first: String,
        second: String,
    },
    #[error("the links form a cycle through link '{link}'")]
    Cycle { link: String },
    #[error("the model has several root links: {roots}")]
    SeveralRoots { roots: String },
    #[error("the model has no link")]
    NoLink,
    #[error("duplicate {what} name '{name}'")]
    Duplicate { what: &'static str, name: String },
    #[error("joint '{joint}': axis has zero length")]
    ZeroAxis { joint: String },
    #[error("{element}: field '{field}' is not a finite number")]
    NonFinite {
        element: String,
        field: &'static str,
    },
    #[error("link '{link}': negative mass {mass}")]
    NegativeMass { link: String, mass: f64 },
    #[error(
        "link '{link}': inertia tensor is not positive semi-definite (eigenvalues {eigenvalues:?})"
    )]
    InertiaNotPsd { link: String, eigenvalues: [f64; 3] },
    #[error("URDF document of {bytes} bytes is larger than the {limit} accepted")]
    TooLarge { bytes: u64, limit: usize },
    #[error("URDF XML error: line {line}: elements nested deeper than {limit}")]
    TooDeep { line: usize, limit: usize },
    #[error("{element}: field '{field}' = {value} is out of range: {expected}")]
    OutOfRange {
        element: String,
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    #[error("joint '{joint}': <mimic joint=\"{leader}\"> is not supported (the joint would be driven by another, which the controller does not model): remove the tag in a copy of the URDF, and the joint moves on its own")]
    MimicUnsupported { joint: String, leader: String },
    #[error("joint '{joint}': lower limit {lower} is above upper limit {upper}")]
    LimitsInverted {
        joint: String,
        lower: f64,
        upper: f64,
    },
}

/// A frame name that the model does not know.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error("unknown frame '{name}'{hint}")]
pub struct UnknownFrame {
    pub name: String,
    /// The closest frame names ("; did you mean ...?"), or empty.
    pub hint: String,
}
