//! Errors of a model spec (`--model`, `load_model`): a name or path that names no model, a
//! built-in model with bad parameters, a random model out of range.

use thiserror::Error;

/// A model spec that names no model, or a built-in model with bad parameters.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ModelSpecError {
    /// A root joint asked of a loader that cannot add one.
    #[error("root joint '{root}': the {loader} loader adds none (URDF, TOML, DH, planar and built-in models do{hint})")]
    RootUnsupported {
        /// The loader (`MJCF`, `random model`).
        loader: &'static str,
        /// The root asked for, as the command line spells it (`free-flyer`).
        root: &'static str,
        /// How to get one anyway (MJCF: a `<freejoint/>` in the file), or empty.
        hint: &'static str,
    },
    /// Neither a file path nor a built-in name.
    #[error("unknown model '{spec}': give a .urdf, .toml or .xml (MJCF) path or one of the built-in models: {known}")]
    Unknown {
        /// The spec given.
        spec: String,
        /// The built-in models, as [`crate::builtin::help`] lists them.
        known: String,
    },
    /// A built-in arm this build leaves out.
    #[error(
        "{name} is not built into this armdyn (built without the feature `{feature}`; its licence \
         is in crates/armdyn/robots/README.md): load the URDF file instead"
    )]
    NotBuiltIn {
        /// The arm.
        name: String,
        /// The cargo feature that builds it in.
        feature: &'static str,
    },
    /// `planar2` with another number of links.
    #[error("planar2 needs 2 links, got {links}")]
    Planar2Links {
        /// The number of links given.
        links: usize,
    },
    /// A planar arm without links.
    #[error("a planar arm needs at least one link")]
    PlanarNoLinks,
    /// A planar parameter vector of the wrong length.
    #[error("{what} has {got} entries for {links} links")]
    PlanarParameterCount {
        /// The parameter (`m`, `L`, `I`, `b`, `fc`).
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of links.
        links: usize,
    },
    /// A planar parameter that is negative or not finite.
    #[error("{what}{link} = {value} must be finite and ≥ 0")]
    PlanarParameter {
        /// The parameter.
        what: &'static str,
        /// The link (1-based).
        link: usize,
        /// The value given.
        value: f64,
    },
    /// A planar arm's gravity that is not finite.
    #[error("g = {0} is not finite")]
    PlanarGravity(f64),
    /// `planarN` with N outside 1..=1000.
    #[error("planar{links}: the number of links must be 1..=1000")]
    PlanarSize {
        /// N.
        links: usize,
    },
    /// A planar parameter that is not `key=value`.
    #[error("planar{links}: parameter '{text}' is not key=value")]
    PlanarNotKeyValue {
        /// N.
        links: usize,
        /// The text given.
        text: String,
    },
    /// A planar parameter whose value is not a number.
    #[error("planar{links}: parameter {key} = '{value}' is not a number")]
    PlanarNotANumber {
        /// N.
        links: usize,
        /// The key.
        key: String,
        /// The value text.
        value: String,
    },
    /// A planar parameter key that names no parameter.
    #[error("planar{links}: unknown parameter '{key}' (known: m, L, I, b, fc with an optional link number, and g)")]
    PlanarUnknownKey {
        /// N.
        links: usize,
        /// The key.
        key: String,
    },
    /// A planar parameter key whose link number does not parse.
    #[error("planar{links}: bad key '{key}'")]
    PlanarBadKey {
        /// N.
        links: usize,
        /// The key.
        key: String,
    },
    /// A planar parameter key naming a link past N.
    #[error("planar{links}: '{key}' names link {link}, but links are 1..={links}")]
    PlanarLinkOutOfRange {
        /// N.
        links: usize,
        /// The key.
        key: String,
        /// The link it names.
        link: usize,
    },
    /// `random:N` with N not a positive integer.
    #[error("{spec}: N = '{text}' must be a positive integer")]
    RandomCount {
        /// The spec given.
        spec: String,
        /// The N text.
        text: String,
    },
    /// `random:N` with N past [`crate::model::MAX_JOINTS`].
    #[error("{spec}: N = {joints}: at most {limit} joints are supported")]
    RandomCountTooLarge {
        /// The spec given.
        spec: String,
        /// N.
        joints: usize,
        /// The bound.
        limit: usize,
    },
    /// A random model of more joints than [`crate::model::MAX_JOINTS`].
    #[error("a random model of {joints} joints: at most {limit} are supported")]
    RandomTooLarge {
        /// N.
        joints: usize,
        /// The bound.
        limit: usize,
    },
    /// `random:N:SEED` with SEED not an integer.
    #[error("{spec}: SEED = '{text}' must be a non-negative integer")]
    RandomSeed {
        /// The spec given.
        spec: String,
        /// The SEED text.
        text: String,
    },
    /// A random model asked of a build without the `testing` feature.
    #[error("random models ({joints} joints asked for) need armdyn's `testing` feature")]
    RandomNeedsTesting {
        /// N.
        joints: usize,
    },
    /// Text after SEED.
    #[error("{spec}: unexpected ':{extra}' (use random:N, random:N:SEED or random-tree:N[:SEED])")]
    RandomExtra {
        /// The spec given.
        spec: String,
        /// What follows SEED.
        extra: String,
    },
}
