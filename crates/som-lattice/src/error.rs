//! The crate's error type.

/// Everything that can be wrong with a lattice, a schedule or a map's weights.
///
/// Each message names the offending field and value and the expected form.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LatticeError {
    /// The shape has no axes.
    #[error("lattice shape must have >= 1 axis, got 0 axes")]
    NoAxes,
    /// An axis has side 0.
    #[error("lattice side {axis} must be >= 1, got 0 (shape {shape:?})")]
    ZeroSide {
        /// Which axis (0-based).
        axis: usize,
        /// The whole shape, for context.
        shape: Vec<usize>,
    },
    /// The product of the sides overflows `usize`.
    #[error(
        "lattice shape {shape:?} must have a node count that fits in usize, got an overflowing product"
    )]
    TooManyNodes {
        /// The whole shape.
        shape: Vec<usize>,
    },
    /// A schedule end point is not finite and positive.
    #[error("schedule {field} must be finite and > 0, got {value}")]
    InvalidSchedule {
        /// `"initial"` or `"final"`.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The number of weight vectors differs from the number of lattice nodes.
    #[error("weights must have one vector per lattice node ({expected}), got {got}")]
    WeightCount {
        /// The lattice's node count.
        expected: usize,
        /// The number of weight vectors given.
        got: usize,
    },
    /// A weight component is NaN or infinite.
    #[error("weights[{index}][{component}] must be finite, got {value}")]
    NonFiniteWeight {
        /// The node.
        index: usize,
        /// The component of that node's weight vector.
        component: usize,
        /// The rejected value.
        value: f64,
    },
}
