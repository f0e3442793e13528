//! The ranges and tick labels of a panel's axes.

use super::draw::{LOG_FLOOR, Panel};

/// Fraction of a panel's height above the data kept for its span bars
/// (see [`super::draw::Span`]), where it has any.
pub(super) const SPAN_BAND: f64 = 0.14;

/// Smallest and largest value of the panel's series and guides, if it has
/// any.
fn extent(panel: &Panel) -> Option<(f64, f64)> {
    let values = panel
        .series
        .iter()
        .flat_map(|(_, p)| p.iter().map(|&(_, y)| y))
        .chain(panel.guides.iter().map(|g| g.value));
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
        (lo.min(y), hi.max(y))
    });
    lo.is_finite().then_some((lo, hi))
}

/// The y range of `panel`: [`log_range`] or [`linear_range`], with room
/// above for its span bars where it has any.
pub(super) fn y_range(panel: &Panel) -> (f64, f64) {
    let (lo, hi) = if panel.log {
        log_range(panel)
    } else {
        linear_range(panel)
    };
    if panel.spans.is_empty() {
        return (lo, hi);
    }
    let stretch = 1.0 / (1.0 - SPAN_BAND);
    if panel.log {
        (lo, lo * (hi / lo).powf(stretch))
    } else {
        (lo, lo + (hi - lo) * stretch)
    }
}

/// The value a fraction `f` (0 bottom, 1 top) up an axis from `lo` to `hi`.
pub(super) fn at_fraction(lo: f64, hi: f64, f: f64, log: bool) -> f64 {
    if log {
        lo * (hi / lo).powf(f)
    } else {
        lo + (hi - lo) * f
    }
}

/// Whole decades around the panel's values, floored at [`LOG_FLOOR`].
fn log_range(panel: &Panel) -> (f64, f64) {
    let Some((lo, hi)) = extent(panel) else {
        return (LOG_FLOOR, 1.0);
    };
    let (lo, hi) = (lo.max(LOG_FLOOR), hi.max(LOG_FLOOR));
    // The 1e-9 keeps an exact power of ten (the floor) on its own decade.
    let lo = 10f64.powi((lo.log10() + 1e-9).floor() as i32);
    // At least four decades, so that the axis always carries labels.
    let hi = 10f64.powi((hi.log10() - 1e-9).ceil() as i32).max(lo * 1e4);
    (lo, hi)
}

/// The panel's values with 5% padding; a flat series gets a span of at
/// least `1e-6` or `1e-3` of its value, so roundoff is not blown up to fill
/// the axes.
fn linear_range(panel: &Panel) -> (f64, f64) {
    let Some((lo, hi)) = extent(panel) else {
        return (-1.0, 1.0);
    };
    let centre = 0.5 * (lo + hi);
    let half = (0.5 * (hi - lo)).max(1e-6).max(1e-3 * centre.abs());
    (centre - 1.05 * half, centre + 1.05 * half)
}

/// A tick label with as many decimals as the axis span needs.
pub(super) fn linear_tick(v: f64, span: f64) -> String {
    let magnitude = v.abs().max(span);
    if magnitude >= 1e6 || (span < 1e-3 && magnitude < 1e-2) {
        return format!("{v:.2e}");
    }
    let step = span / 8.0;
    let decimals = if step > 0.0 {
        (-step.log10().floor()).clamp(0.0, 6.0) as usize
    } else {
        0
    };
    // No "-0" for a tick at zero.
    let v = if v.abs() < 0.5 * 10f64.powi(-(decimals as i32)) {
        0.0
    } else {
        v
    };
    format!("{v:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plots::draw::{Guide, Span};

    #[test]
    fn tick_labels_fit_the_span() {
        assert_eq!(linear_tick(2.0, 3.0), "2.0");
        assert_eq!(linear_tick(-0.000001, 3.0), "0.0");
        assert_eq!(linear_tick(14480.0, 30.0), "14480");
        assert_eq!(linear_tick(0.25, 0.5), "0.25");
    }

    #[test]
    fn log_range_is_whole_decades_with_zeros_on_the_floor() {
        let panel = Panel {
            series: vec![("a".into(), vec![(0.0, 0.0), (1.0, 3e-16), (2.0, 2e-3)])],
            ..Panel::new("", true)
        };
        let (lo, hi) = log_range(&panel);
        assert!((lo / LOG_FLOOR - 1.0).abs() < 1e-12 && (hi / 1e-2 - 1.0).abs() < 1e-12);
        let zeros = Panel {
            series: vec![("a".into(), vec![(0.0, 0.0)])],
            ..panel
        };
        let (lo, hi) = log_range(&zeros);
        assert!((hi / lo / 1e4 - 1.0).abs() < 1e-9);
    }

    #[test]
    fn guides_are_inside_the_range_and_span_bars_above_the_data() {
        let mut panel = Panel {
            series: vec![("a".into(), vec![(0.0, 14_000.0), (1.0, 15_000.0)])],
            guides: vec![
                Guide {
                    label: "min".into(),
                    value: 0.0,
                },
                Guide {
                    label: "max".into(),
                    value: 21_702.0,
                },
            ],
            ..Panel::new("", false)
        };
        let (lo, hi) = y_range(&panel);
        assert!(lo < 0.0 && hi > 21_702.0, "{lo} {hi}");
        panel.spans.push(Span {
            series: 0,
            from: 0.0,
            to: 0.5,
        });
        let (lo2, hi2) = y_range(&panel);
        assert_eq!(lo2, lo);
        // The data keep the bottom 1 - SPAN_BAND of the height.
        let data_top = at_fraction(lo2, hi2, 1.0 - SPAN_BAND, false);
        assert!((data_top - hi).abs() < 1e-9 * hi, "{data_top} {hi}");
        let log = at_fraction(1e-10, 1.0, 0.5, true);
        assert!((log / 1e-5 - 1.0).abs() < 1e-12);
    }
}
