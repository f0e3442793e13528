//! The printed size of a picture: `--print-width 8.5cm` says how wide a
//! frame, a still or a plot is printed, so that fonts and lines can be
//! given in points (1/72 in) and come out at that size on paper.

use std::fmt;
use std::str::FromStr;

/// Points in one inch.
pub const POINTS_PER_INCH: f64 = 72.0;
/// Millimetres in one inch.
pub const MM_PER_INCH: f64 = 25.4;

/// Narrowest printed width accepted, mm (a thumbnail).
pub const MIN_MM: f64 = 10.0;
/// Widest printed width accepted, mm (a poster, A0's long side).
pub const MAX_MM: f64 = 1200.0;

/// How wide a picture is printed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintWidth {
    mm: f64,
}

impl PrintWidth {
    /// One column of a two-column paper: 8.5 cm, the default.
    pub const COLUMN: PrintWidth = PrintWidth { mm: 85.0 };
    /// The full text width of a two-column paper: 17.8 cm.
    pub const PAGE: PrintWidth = PrintWidth { mm: 178.0 };

    /// A width in millimetres, checked against [`MIN_MM`]..=[`MAX_MM`].
    pub fn from_mm(mm: f64) -> Result<PrintWidth, PrintWidthError> {
        if mm.is_finite() && (MIN_MM..=MAX_MM).contains(&mm) {
            Ok(PrintWidth { mm })
        } else {
            Err(PrintWidthError::OutOfRange(mm))
        }
    }

    /// The width, mm.
    pub fn mm(self) -> f64 {
        self.mm
    }

    /// The width, points.
    pub fn points(self) -> f64 {
        self.mm / MM_PER_INCH * POINTS_PER_INCH
    }

    /// Pixels per point for a picture `width_px` pixels wide printed at
    /// this width.
    pub fn px_per_point(self, width_px: u32) -> f64 {
        f64::from(width_px) / self.points()
    }
}

// The width is always finite (checked on the way in), so `==` is an
// equivalence.
impl Eq for PrintWidth {}

impl Default for PrintWidth {
    fn default() -> Self {
        PrintWidth::COLUMN
    }
}

impl fmt::Display for PrintWidth {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}cm", self.mm / 10.0)
    }
}

/// Why a printed width was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PrintWidthError {
    /// No unit, or one not known.
    #[error("expected a length with a unit, e.g. 8.5cm, 85mm or 3.35in; got {0:?}")]
    Unit(String),
    /// Not a number before the unit.
    #[error("expected a number before the unit, e.g. 8.5cm; got {0:?}")]
    Number(String),
    /// Outside the accepted range.
    #[error("expected a printed width from 1cm to 120cm; got {0} mm")]
    OutOfRange(f64),
}

impl FromStr for PrintWidth {
    type Err = PrintWidthError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        let (number, per_unit_mm) = if let Some(n) = t.strip_suffix("mm") {
            (n, 1.0)
        } else if let Some(n) = t.strip_suffix("cm") {
            (n, 10.0)
        } else if let Some(n) = t.strip_suffix("in") {
            (n, MM_PER_INCH)
        } else if let Some(n) = t.strip_suffix("pt") {
            (n, MM_PER_INCH / POINTS_PER_INCH)
        } else {
            return Err(PrintWidthError::Unit(s.chars().take(40).collect()));
        };
        let value: f64 = number
            .trim()
            .parse()
            .map_err(|_| PrintWidthError::Number(s.chars().take(40).collect()))?;
        PrintWidth::from_mm(value * per_unit_mm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_column_is_241_points() {
        let w: PrintWidth = "8.5cm".parse().unwrap();
        assert_eq!(w, PrintWidth::COLUMN);
        assert!((w.points() - 240.94).abs() < 0.01);
        assert_eq!("85mm".parse::<PrintWidth>().unwrap(), PrintWidth::COLUMN);
        assert!(("3.35in".parse::<PrintWidth>().unwrap().mm() - 85.09).abs() < 1e-9);
        assert_eq!(w.to_string(), "8.5cm");
    }

    #[test]
    fn bad_widths_are_refused_with_the_reason() {
        assert!(matches!(
            "8.5".parse::<PrintWidth>(),
            Err(PrintWidthError::Unit(_))
        ));
        assert!(matches!(
            "xcm".parse::<PrintWidth>(),
            Err(PrintWidthError::Number(_))
        ));
        for s in ["0cm", "-3cm", "1e9cm", "NaNcm", "infmm"] {
            assert!(s.parse::<PrintWidth>().is_err(), "{s}");
        }
    }
}
