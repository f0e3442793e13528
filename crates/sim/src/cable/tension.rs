//! The cable's tension, taut and elastic, and the slack-to-taut jerk.

use super::{Forces, PairParams, PairState};

/// `mu = mQ mL / (mQ + mL)`, kg: the pair's reduced mass.
pub fn reduced_mass(drone_mass: f64, load_mass: f64) -> f64 {
    drone_mass * load_mass / (drone_mass + load_mass)
}

/// The tension that keeps an inextensible cable at its length, N:
///
/// ```text
/// T = mu (|vL - v|^2 / |r| + q . (FL/mL - FQ/mQ)),   r = xL - x
/// ```
///
/// Derivation: `r'' = FL/mL - FQ/mQ - T q / mu` (gravity cancels: both
/// bodies fall alike), and holding `|r|^2` constant asks `d^2(|r|^2/2)/dt^2
/// = |r'|^2 + r . r'' = 0`. On the constraint `|r| = L` this is the issue's
/// `mu (|vL - v|^2 / L + q . (FL/mL - FQ/mQ))`; with the actual `|r|` the
/// second derivative of `|r|^2` is zero exactly, so an integrator's drift
/// off the length is its truncation error alone. Negative means the
/// cable would have to push: it goes slack.
pub fn taut_tension(params: &PairParams, state: &PairState, forces: &Forces) -> f64 {
    let r = state.relative_position();
    let distance = r.norm();
    let q = r / distance;
    let relative_force = forces.load / params.load_mass - forces.drone / params.drone_mass;
    params.reduced_mass()
        * (state.relative_velocity().norm_squared() / distance + q.dot(&relative_force))
}

/// An elastic cable's tension, N: `T = max(0, k delta + c delta')`, with
/// `delta = |xL - x| - L` the stretch and `delta' = q . (vL - v)` its rate.
/// Zero when slack (`delta <= 0`), and zero when the damping term would
/// make it push (a cable cannot).
pub fn elastic_tension(stiffness: f64, damping: f64, stretch: f64, stretch_rate: f64) -> f64 {
    if stretch <= 0.0 {
        return 0.0;
    }
    (stiffness * stretch + damping * stretch_rate).max(0.0)
}

/// The result of a slack-to-taut jerk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jerk {
    /// The pair just after: positions unchanged, velocities' components
    /// along q made common.
    pub state: PairState,
    /// The impulse on the load, N s, along `-q` (its negative acts on the
    /// drone): `mL (vL+ - vL)`.
    pub load_impulse: f64,
    /// Kinetic energy lost, J: [`jerk_energy_loss`].
    pub energy_lost: f64,
}

/// A perfectly inelastic impulse along `q` at the instant the cable comes
/// taut: the components along q of both velocities become the common
///
/// ```text
/// vc = (mQ v + mL vL) . q / (mQ + mL)
/// ```
///
/// and the rest is unchanged, so momentum is conserved (equal and opposite
/// impulses along q) and the relative velocity along q becomes zero. The
/// kinetic energy lost is `mu (q . (vL - v))^2 / 2` (that of the relative
/// motion along q, in the centre-of-mass frame).
pub fn jerk(params: &PairParams, state: &PairState) -> Jerk {
    let (mq, ml) = (params.drone_mass, params.load_mass);
    let q = state.relative_position().normalize();
    let along_drone = state.drone_velocity.dot(&q);
    let along_load = state.load_velocity.dot(&q);
    let common = (mq * along_drone + ml * along_load) / (mq + ml);
    let after = PairState {
        drone_velocity: state.drone_velocity + q * (common - along_drone),
        load_velocity: state.load_velocity + q * (common - along_load),
        ..*state
    };
    Jerk {
        state: after,
        load_impulse: -ml * (common - along_load),
        energy_lost: jerk_energy_loss(params, state),
    }
}

/// `mu (q . (vL - v))^2 / 2`, J: the energy a perfectly inelastic jerk
/// removes from the pair in `state` (the instant before it).
pub fn jerk_energy_loss(params: &PairParams, state: &PairState) -> f64 {
    let closing = state.stretch_rate();
    0.5 * params.reduced_mass() * closing * closing
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;

    #[test]
    fn elastic_cable_neither_pushes_when_slack_nor_when_damping_outweighs_the_stretch() {
        assert_eq!(elastic_tension(20.0, 0.5, -1e-3, 5.0), 0.0);
        assert_eq!(elastic_tension(20.0, 0.5, 0.0, 5.0), 0.0);
        assert_eq!(elastic_tension(20.0, 0.5, 1e-3, -1.0), 0.0); // 0.02 - 0.5 < 0
        assert_eq!(elastic_tension(20.0, 0.5, 1e-3, 0.02), 0.02 + 0.01);
    }

    #[test]
    fn jerk_conserves_momentum_and_loses_the_relative_energy_along_q_in_any_pose() {
        let p = PairParams {
            drone_mass: 0.027,
            load_mass: 0.010,
            length: 0.5,
            gravity: 9.81,
        };
        let ke = |s: &PairState| {
            0.5 * p.drone_mass * s.drone_velocity.norm_squared()
                + 0.5 * p.load_mass * s.load_velocity.norm_squared()
        };
        for (q, v, vl) in [
            (
                Vector3::new(0.3, 0.0, 0.4),
                Vector3::new(0.1, -0.2, 0.0),
                Vector3::new(1.0, 0.5, 2.0),
            ),
            (
                Vector3::new(-0.1, 0.2, 0.3),
                Vector3::new(3.0, 1.0, -1.0),
                Vector3::new(-2.0, 0.0, 0.7),
            ),
        ] {
            let r = q.normalize() * p.length;
            let s = PairState {
                drone_position: Vector3::new(1.0, 2.0, -3.0),
                drone_velocity: v,
                load_position: Vector3::new(1.0, 2.0, -3.0) + r,
                load_velocity: vl,
            };
            let j = jerk(&p, &s);
            let momentum =
                |s: &PairState| s.drone_velocity * p.drone_mass + s.load_velocity * p.load_mass;
            let dp = (momentum(&j.state) - momentum(&s)).norm();
            let lost = ke(&s) - ke(&j.state);
            assert!(dp < 1e-16, "{dp}");
            assert!(
                (lost - j.energy_lost).abs() < 1e-14 * ke(&s),
                "{lost} vs {}",
                j.energy_lost
            );
            // Across q nothing changes; along q the two velocities agree.
            let qn = r.normalize();
            let across = |w: Vector3<f64>| w - qn * w.dot(&qn);
            assert!((across(j.state.drone_velocity) - across(v)).norm() < 1e-15);
            assert!((across(j.state.load_velocity) - across(vl)).norm() < 1e-15);
            assert!(j.state.stretch_rate().abs() < 1e-15);
            assert_eq!(j.state.load_position, s.load_position);
        }
    }
}
