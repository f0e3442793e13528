//! The unit of a swept field and of a sweep's metric, for the figure's
//! labels: a field's is the unit its bound is checked in
//! (`crate::scenario::limits`, the table in docs/scenario-format.md).

use crate::scenario::limits::{self, Bound};

/// The fields of the scenario format with a unit, without their `[i]`
/// indices, and the bound each is checked against.
const FIELDS: [(&str, &Bound); 47] = [
    ("duration", &limits::DURATION),
    ("dt", &limits::DT),
    ("vehicle.mass", &limits::MASS),
    ("vehicle.arm_length", &limits::ARM_LENGTH),
    ("vehicle.inertia", &limits::INERTIA),
    ("vehicle.thrust_coefficient", &limits::THRUST_COEFFICIENT),
    ("vehicle.moment_coefficient", &limits::MOMENT_COEFFICIENT),
    ("vehicle.gravity", &limits::GRAVITY),
    ("initial.position", &limits::POSITION),
    ("initial.velocity", &limits::VELOCITY),
    ("initial.angular_velocity", &limits::ANGULAR_VELOCITY),
    ("initial.euler_deg", &limits::EULER_DEG),
    ("rotors.rpm", &limits::RPM),
    ("rotors.schedule.rpm", &limits::RPM),
    ("rotors.schedule.t", &limits::SCHEDULE_T),
    ("controller.kx", &limits::KX),
    ("controller.kv", &limits::KV),
    ("controller.kr", &limits::KR),
    ("controller.kw", &limits::KW),
    ("controller.min_rpm", &limits::RPM),
    ("controller.max_rpm", &limits::RPM),
    ("controller.initial_rpm", &limits::RPM),
    (
        "controller.motor_time_constant",
        &limits::MOTOR_TIME_CONSTANT,
    ),
    ("reference.position", &limits::POSITION),
    ("reference.centre", &limits::POSITION),
    ("reference.altitude", &limits::POSITION),
    ("reference.yaw_deg", &limits::EULER_DEG),
    ("reference.radius", &limits::REFERENCE_SIZE),
    ("reference.half_length", &limits::REFERENCE_SIZE),
    ("reference.half_width", &limits::REFERENCE_SIZE),
    ("reference.period", &limits::PERIOD),
    ("load.mass", &limits::LOAD_MASS),
    ("load.radius", &limits::LOAD_RADIUS),
    ("load.position", &limits::POSITION),
    ("load.velocity", &limits::VELOCITY),
    ("cable.length", &limits::CABLE_LENGTH),
    ("cable.stiffness", &limits::STIFFNESS),
    ("cable.damping", &limits::DAMPING),
    ("ground.height", &limits::GROUND_HEIGHT),
    ("ground.stiffness", &limits::CONTACT_STIFFNESS),
    ("ground.damping", &limits::CONTACT_DAMPING),
    ("ground.slip_speed", &limits::CONTACT_SLIP_SPEED),
    ("ground_effect.rotor_radius", &limits::ROTOR_RADIUS),
    ("ground_effect.clip_height", &limits::CLIP_HEIGHT),
    ("wind.velocity", &limits::WIND),
    ("wind.turbulence.w20", &limits::W20),
    ("wind.turbulence.airspeed", &limits::AIRSPEED),
];

/// Fields in whole units without a bound of their own.
const COUNTS: [(&str, &str); 2] = [("fps", "Hz"), ("controller.rate", "Hz")];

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
        .find(|(k, _)| *k == key)
        .map(|(_, b)| b.unit)
        .or_else(|| COUNTS.iter().find(|(k, _)| *k == key).map(|(_, u)| *u))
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
