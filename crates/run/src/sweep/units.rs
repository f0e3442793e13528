//! The unit of a swept field and of a sweep's metric, for the figure's
//! labels: a field's is the unit its bound is checked in
//! (`crate::scenario::limits::FIELDS`, the table in docs/scenario-format.md).

use crate::scenario::limits::FIELDS;

/// The unit of the field at `path` (`initial.angular_velocity[2]`,
/// `vehicle[1].mass`), where it has one: `None` for a number without a
/// unit (a friction coefficient) or a field not known here.
pub fn field_unit(path: &str) -> Option<&'static str> {
    let mut key = String::with_capacity(path.len());
    let mut depth = 0usize;
    for c in path.chars() {
        match c {
            '[' => depth += 1,
            ']' => depth = depth.saturating_sub(1),
            _ if depth == 0 => key.push(c),
            _ => {}
        }
    }
    FIELDS
        .iter()
        .find(|f| f.name == key)
        .map(|f| f.bound.unit)
        .filter(|u| !u.is_empty())
}

/// The unit of a metric of the sweep's table (see `super::plot::METRICS`),
/// where it has one.
pub fn metric_unit(metric: &str) -> Option<&'static str> {
    match metric {
        "max_tilt_deg" => Some("deg"),
        "max_position_error" => Some("m"),
        "saturated_time" | "non_finite_t" | "t_end" => Some("s"),
        // Relative drifts: a ratio.
        _ => None,
    }
}

/// `name (unit)`, or `name` where it has none.
pub fn label(name: &str, unit: Option<&str>) -> String {
    match unit {
        Some(u) => format!("{name} ({u})"),
        None => name.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_have_their_bounds_unit_whatever_their_index() {
        assert_eq!(field_unit("initial.angular_velocity[2]"), Some("rad/s"));
        assert_eq!(field_unit("vehicle.mass"), Some("kg"));
        assert_eq!(field_unit("cable[0].length"), Some("m"));
        assert_eq!(field_unit("fps"), Some("Hz"));
        assert_eq!(field_unit("ground.friction"), None);
        assert_eq!(field_unit("no.such"), None);
        assert_eq!(label("duration", field_unit("duration")), "duration (s)");
        assert_eq!(metric_unit("max_tilt_deg"), Some("deg"));
    }
}
