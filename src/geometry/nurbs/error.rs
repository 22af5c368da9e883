//! Typed errors of the NURBS core. The build stage turns each into a
//! diagnostic with the span of the offending fault.

use std::fmt;

/// A parameter direction of a surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Direction {
    /// Across the rows of the control net (index `i`).
    U,
    /// Along a row of the control net (index `j`).
    V,
}

impl fmt::Display for Direction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Direction::U => "u",
            Direction::V => "v",
        })
    }
}

/// Why a surface could not be built or changed.
#[derive(Clone, Debug, PartialEq)]
pub enum NurbsError {
    /// Degree outside `1..=MAX_DEGREE`.
    DegreeOutOfRange { direction: Direction, degree: usize },
    /// Degree must be below the number of control points in that direction.
    DegreeTooHigh {
        direction: Direction,
        degree: usize,
        count: usize,
    },
    /// Fewer than two control (or data) points in a direction.
    TooFewPoints { direction: Direction, count: usize },
    /// `points.len()` or `weights.len()` differs from `nu * nv`.
    CountMismatch {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    /// Knot vector length must be `count + degree + 1`.
    KnotCount {
        direction: Direction,
        expected: usize,
        found: usize,
    },
    /// A knot is NaN or infinite.
    NonFiniteKnot { direction: Direction, index: usize },
    /// Knot `index` is smaller than knot `index - 1`.
    DecreasingKnots { direction: Direction, index: usize },
    /// The first or last `degree + 1` knots are not all equal, or the domain
    /// is empty.
    NotClamped { direction: Direction },
    /// An interior knot repeats more than `degree` times: the surface would be
    /// discontinuous there.
    KnotMultiplicity {
        direction: Direction,
        index: usize,
        multiplicity: usize,
    },
    /// A weight is zero, negative, NaN or infinite.
    InvalidWeight { index: usize, weight: f64 },
    /// A coordinate (or a coordinate times its weight) is NaN or infinite.
    NonFiniteCoordinate { index: usize },
    /// `(i, j)` is outside the control net.
    IndexOutOfRange {
        i: usize,
        j: usize,
        nu: usize,
        nv: usize,
    },
    /// Interpolation: consecutive data points coincide along every line in
    /// `direction` (at `index`), or every line there has zero length, so no
    /// chord-length parameters exist.
    CoincidentPoints { direction: Direction, index: usize },
    /// Interpolation: the collocation matrix is singular or the solution is not
    /// finite.
    SingularSystem { direction: Direction },
}

impl fmt::Display for NurbsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use NurbsError::*;
        match self {
            DegreeOutOfRange { direction, degree } => write!(
                f,
                "degree {degree} in {direction} is outside 1..={}",
                super::MAX_DEGREE
            ),
            DegreeTooHigh { direction, degree, count } => write!(
                f,
                "degree {degree} in {direction} needs more than {count} control points"
            ),
            TooFewPoints { direction, count } => {
                write!(f, "{count} point(s) in {direction}; at least 2 are needed")
            }
            CountMismatch { what, expected, found } => {
                write!(f, "expected {expected} {what}, found {found}")
            }
            KnotCount { direction, expected, found } => write!(
                f,
                "knot vector in {direction} has {found} knots; expected {expected} (control points + degree + 1)"
            ),
            NonFiniteKnot { direction, index } => {
                write!(f, "knot {index} in {direction} is not a finite number")
            }
            DecreasingKnots { direction, index } => {
                write!(f, "knot {index} in {direction} is smaller than the one before it")
            }
            NotClamped { direction } => write!(
                f,
                "knot vector in {direction} is not clamped: the first and last degree+1 knots must be equal and the domain non-empty"
            ),
            KnotMultiplicity { direction, index, multiplicity } => write!(
                f,
                "interior knot {index} in {direction} repeats {multiplicity} times, more than the degree"
            ),
            InvalidWeight { index, weight } => {
                write!(f, "weight {weight} of control point {index} is not a positive finite number")
            }
            NonFiniteCoordinate { index } => {
                write!(f, "control point {index} has a coordinate that is not finite")
            }
            IndexOutOfRange { i, j, nu, nv } => {
                write!(f, "control point ({i}, {j}) is outside the {nu} x {nv} net")
            }
            CoincidentPoints { direction, index } => write!(
                f,
                "points coincide in {direction} at {index}: no chord-length parameters exist"
            ),
            SingularSystem { direction } => {
                write!(f, "interpolation system in {direction} is singular")
            }
        }
    }
}

impl std::error::Error for NurbsError {}
