//! Why a figure could not be drawn, and the checks of the input shared by the figures.

use plotters::prelude::DrawingAreaErrorKind;

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// An input that must hold at least one element holds none.
    #[error("{what} is empty; expected at least one element")]
    Empty {
        /// The input, e.g. `panels[0].bands`.
        what: String,
    },
    /// A number is NaN or infinite.
    #[error("{what} is {value}; expected a finite number")]
    NonFinite {
        /// The input, e.g. `panels[0].bands[1].median[17]`.
        what: String,
        /// The offending value.
        value: f64,
    },
    /// A number lies outside what the input allows.
    #[error("{what} is {value}; expected {expected}")]
    OutOfRange {
        /// The input, e.g. `panels[0].references[1].0`.
        what: String,
        /// The offending value.
        value: f64,
        /// What was expected, e.g. `within 0..1`.
        expected: String,
    },
    /// A per-trial series does not have one value per trial.
    #[error("{what} has {found} values; expected {expected}, one per trial")]
    LengthMismatch {
        /// The input, e.g. `panels[0].bands[1].p90`.
        what: String,
        /// Number of trials.
        expected: usize,
        /// Number of values found.
        found: usize,
    },
    /// Nothing of a panel can be drawn on the logarithmic error axis.
    #[error("{what} has no positive error; a logarithmic axis needs at least one value > 0")]
    NothingPositive {
        /// The panel, e.g. `panels[1]`.
        what: String,
    },
    /// The work-space box's min corner exceeds its max corner.
    #[error("{what}: min.{axis} = {min} exceeds max.{axis} = {max}; expected (min, max) corners")]
    InvertedBox {
        /// The input, e.g. `work_space`.
        what: String,
        /// `x`, `y` or `z`.
        axis: char,
        /// The min corner's coordinate.
        min: f64,
        /// The max corner's coordinate.
        max: f64,
    },
    /// A list does not have one element per item of another (e.g. one `w` per neuron).
    #[error("{what} has {found} elements; expected {expected}, one per {per}")]
    WrongCount {
        /// The input, e.g. `stages[1].w`.
        what: String,
        /// The number of elements expected.
        expected: usize,
        /// The number found.
        found: usize,
        /// What each element stands for, e.g. `neuron`.
        per: &'static str,
    },
    /// Plotters failed while drawing the figure.
    #[error("drawing {figure}")]
    Draw {
        /// The figure, e.g. `learning curves`.
        figure: &'static str,
        /// What plotters reported.
        #[source]
        source: DrawingAreaErrorKind<std::io::Error>,
    },
}

pub(crate) fn empty(what: impl Into<String>) -> FigureError {
    FigureError::Empty { what: what.into() }
}

pub(crate) fn check_value(what: impl FnOnce() -> String, value: f64) -> Result<(), FigureError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(FigureError::NonFinite {
            what: what(),
            value,
        })
    }
}

/// Checks one curve: `x` not empty, every column one value per `x` and finite. Widens the `x`
/// range by `x` and the `y` range by the positive values of the other columns.
pub(crate) fn check_curve(
    what: &dyn Fn(&str) -> String,
    x: (&str, &[f64]),
    ys: [(&str, &[f64]); 3],
    (x_lo, x_hi): (&mut f64, &mut f64),
    (y_lo, y_hi): (&mut f64, &mut f64),
) -> Result<(), FigureError> {
    if x.1.is_empty() {
        return Err(empty(what(x.0)));
    }
    for (field, values) in std::iter::once(x).chain(ys) {
        if values.len() != x.1.len() {
            return Err(FigureError::LengthMismatch {
                what: what(field),
                expected: x.1.len(),
                found: values.len(),
            });
        }
        for (k, &v) in values.iter().enumerate() {
            check_value(|| format!("{}[{k}]", what(field)), v)?;
            if field == x.0 {
                (*x_lo, *x_hi) = (x_lo.min(v), x_hi.max(v));
            } else if v > 0.0 {
                (*y_lo, *y_hi) = (y_lo.min(v), y_hi.max(v));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(x: &[f64], ys: [&[f64]; 3]) -> Result<[f64; 4], FigureError> {
        let (mut x_lo, mut x_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        check_curve(
            &|field| format!("c.{field}"),
            ("x", x),
            [("a", ys[0]), ("b", ys[1]), ("c", ys[2])],
            (&mut x_lo, &mut x_hi),
            (&mut y_lo, &mut y_hi),
        )?;
        Ok([x_lo, x_hi, y_lo, y_hi])
    }

    #[test]
    fn a_curve_widens_the_ranges_by_its_x_and_its_positive_y() {
        let r = check(&[3.0, 1.0], [&[0.5, -1.0], &[0.0, 2.0], &[0.25, 0.5]]).unwrap();
        assert_eq!(r, [1.0, 3.0, 0.25, 2.0]);
    }

    #[test]
    fn bad_curves_are_named_in_the_error() {
        let e = check(&[], [&[], &[], &[]]).unwrap_err();
        assert!(
            matches!(&e, FigureError::Empty { what } if what == "c.x"),
            "{e}"
        );
        let e = check(&[1.0], [&[1.0], &[1.0, 2.0], &[1.0]]).unwrap_err();
        assert!(
            matches!(&e, FigureError::LengthMismatch { what, expected: 1, found: 2 } if what == "c.b"),
            "{e}"
        );
        let e = check(&[1.0, 2.0], [&[1.0, 1.0], &[1.0, 1.0], &[1.0, f64::NAN]]).unwrap_err();
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "c.c[1]"),
            "{e}"
        );
        assert_eq!(e.to_string(), "c.c[1] is NaN; expected a finite number");
    }
}
