//! Ground effect: the thrust factor `T_IGE / T_OGE` of one rotor from the
//! height `h` of its hub above the ground.
//!
//! Two models, both functions of `rho = r / (4 h)` with the rotor radius r:
//! - Cheeseman & Bennett (1955, "The effect of the ground on a helicopter
//!   rotor in forward flight", ARC R&M 3021), method of images for one
//!   rotor in hover: `k = 1 / (1 - rho^2)`. Singular at `h = r/4`.
//! - gym-pybullet-drones (Panerati et al. 2021, `BaseAviary._groundEffect`),
//!   fitted for the Crazyflie: the extra force is `C rho^2` times the
//!   rotor's thrust, so `k = 1 + C rho^2`, `C = 11.37`
//!   (`GND_EFF_COEFF` of their `cf2x.urdf`).
//!
//! Each is held below a clipping height: `k(h) = k(max(h, h_clip))`, so it
//! is finite, continuous and non-increasing in h everywhere. Clips:
//! - gym: theirs, `GND_EFF_H_CLIP = 0.25 r sqrt(15 kF w_max^2 C / T_max)`
//!   with `T_max = 4 kF w_max^2`, i.e. `(r/4) sqrt(15 C / 4)` (37.71 mm
//!   for the Crazyflie), where the factor is `1 + 4/15`.
//! - Cheeseman & Bennett: `h = r/2` (factor 4/3, the same order as the
//!   gym cap), chosen here, well clear of the singularity at `r/4`.
//!
//! The equilibrium height where `k(h) 4 kF w^2 = m g` (four equal rotors,
//! level) has a closed form for each ([`GroundEffect::equilibrium_height`]);
//! it does not depend on the units of kF, only on the ratio
//! `q = m g / (4 kF w^2)`: gym `h* = (r/4) sqrt(C / (q - 1))`,
//! Cheeseman & Bennett `h* = (r/4) / sqrt(1 - 1/q)`.

use nalgebra::{Matrix3, Vector3};

use crate::RotorLayout;

/// Height of each rotor hub above the ground plane `z = ground_z` (NED),
/// m: `h_i = ground_z - (x + R r_i)_z`, with the centre of mass at `x`
/// and R body to inertial; a tilted rotor uses its own hub's height.
pub fn hub_heights(
    ground_z: f64,
    position: &Vector3<f64>,
    rotation: &Matrix3<f64>,
    layout: &RotorLayout,
) -> [f64; 4] {
    layout
        .positions
        .map(|r| ground_z - (position + rotation * r).z)
}

/// Crazyflie 2.0 rotor radius r, m: gym-pybullet-drones'
/// `cf2x.urdf` `prop_radius` ([`GYM_URDF_ROTOR_RADIUS`]) rounded.
pub const CRAZYFLIE_ROTOR_RADIUS: f64 = 0.0231;

/// gym-pybullet-drones' empirical coefficient C for the Crazyflie, as issue
/// 12 quotes it: `gnd_eff_coeff` ([`GYM_URDF_COEFFICIENT`]) rounded.
pub const GYM_COEFFICIENT: f64 = 11.37;

/// `prop_radius` of gym-pybullet-drones' `cf2x.urdf` unrounded, m.
pub const GYM_URDF_ROTOR_RADIUS: f64 = 2.31348e-2;

/// `gnd_eff_coeff` of gym-pybullet-drones' `cf2x.urdf` unrounded.
pub const GYM_URDF_COEFFICIENT: f64 = 11.36859;

/// Which ground-effect law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GroundEffectModel {
    /// `k = 1 / (1 - (r/(4h))^2)`.
    CheesemanBennett,
    /// `k = 1 + C (r/(4h))^2`.
    Gym {
        /// The coefficient C (11.37 for the Crazyflie).
        coefficient: f64,
    },
}

/// A parameter of the ground effect that is out of range.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum GroundEffectError {
    /// Rotor radius not positive and finite.
    #[error("rotor radius {0} m: expected a positive finite number of metres")]
    Radius(f64),
    /// Gym coefficient not positive and finite.
    #[error("ground-effect coefficient {0}: expected a positive finite number")]
    Coefficient(f64),
    /// Clipping height not finite, or at or below the Cheeseman-Bennett singularity r/4.
    #[error("ground-effect clipping height {0} m: expected finite and above r/4 = {1} m")]
    Clip(f64, f64),
}

/// One rotor's ground effect: law, radius and clipping height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundEffect {
    model: GroundEffectModel,
    radius: f64,
    clip_height: f64,
}

impl GroundEffect {
    /// A ground effect with the given law, rotor radius r (m) and clipping
    /// height (m). The clip must lie above r/4 for Cheeseman & Bennett
    /// (and be positive for the gym law).
    pub fn new(
        model: GroundEffectModel,
        radius: f64,
        clip_height: f64,
    ) -> Result<Self, GroundEffectError> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(GroundEffectError::Radius(radius));
        }
        let floor = match model {
            GroundEffectModel::CheesemanBennett => radius / 4.0,
            GroundEffectModel::Gym { coefficient } => {
                if !(coefficient.is_finite() && coefficient > 0.0) {
                    return Err(GroundEffectError::Coefficient(coefficient));
                }
                0.0
            }
        };
        if !(clip_height.is_finite() && clip_height > floor) {
            return Err(GroundEffectError::Clip(clip_height, radius / 4.0));
        }
        Ok(GroundEffect {
            model,
            radius,
            clip_height,
        })
    }

    /// The gym law for the Crazyflie with its own clip, `(r/4) sqrt(15 C/4)`.
    pub fn gym_crazyflie() -> Self {
        let r = CRAZYFLIE_ROTOR_RADIUS;
        let clip = 0.25 * r * (15.0 * GYM_COEFFICIENT / 4.0).sqrt();
        Self::new(
            GroundEffectModel::Gym {
                coefficient: GYM_COEFFICIENT,
            },
            r,
            clip,
        )
        .expect("the Crazyflie constants are valid")
    }

    /// Cheeseman & Bennett for the Crazyflie rotor, clipped at r/2.
    pub fn cheeseman_bennett_crazyflie() -> Self {
        let r = CRAZYFLIE_ROTOR_RADIUS;
        Self::new(GroundEffectModel::CheesemanBennett, r, 0.5 * r)
            .expect("the Crazyflie constants are valid")
    }

    /// The clipping height, m.
    pub fn clip_height(&self) -> f64 {
        self.clip_height
    }

    /// Thrust factor `T_IGE / T_OGE` at hub height `h` m above the ground
    /// (h below the clip, zero, negative or NaN: the factor at the clip).
    /// Far away it tends to 1 from above; an infinite height gives exactly 1.
    pub fn factor(&self, height: f64) -> f64 {
        // `max` returns the clip for a NaN height as well.
        let h = height.max(self.clip_height);
        let rho = self.radius / (4.0 * h);
        match self.model {
            GroundEffectModel::CheesemanBennett => 1.0 / (1.0 - rho * rho),
            GroundEffectModel::Gym { coefficient } => 1.0 + coefficient * rho * rho,
        }
    }

    /// The factors of four rotors from their hub heights, m.
    pub fn factors(&self, heights: &[f64; 4]) -> [f64; 4] {
        heights.map(|h| self.factor(h))
    }

    /// Height at which four equal rotors, level, each giving `thrust_oge`
    /// out of ground effect, carry `weight` (both N): the root of
    /// `k(h) 4 T_OGE = m g`, closed form (module docs). `None` where the
    /// root lies below the clip (the clipped factor cannot reach it) or
    /// does not exist (`weight <= 4 thrust_oge`: the rotors climb away).
    pub fn equilibrium_height(&self, weight: f64, thrust_oge: f64) -> Option<f64> {
        let q = weight / (4.0 * thrust_oge);
        if !(q.is_finite() && q > 1.0) {
            return None;
        }
        let quarter_r = self.radius / 4.0;
        let h = match self.model {
            GroundEffectModel::CheesemanBennett => quarter_r / (1.0 - 1.0 / q).sqrt(),
            GroundEffectModel::Gym { coefficient } => quarter_r * (coefficient / (q - 1.0)).sqrt(),
        };
        (h >= self.clip_height).then_some(h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::VehicleParams;

    /// m g and the out-of-ground thrust of one rotor at 0.95 of hover, N
    /// (c_T in N/rpm^2, the crate's own units; the ratio is unit-free).
    fn weight_and_thrust_at_95_percent() -> (f64, f64) {
        let p = VehicleParams::default();
        let w = 0.95 * p.hover_rpm();
        (p.mass * p.gravity, p.thrust_coefficient * w * w)
    }

    #[test]
    fn gym_equilibrium_at_95_percent_of_hover_is_59_25_mm_and_balances_weight() {
        let ge = GroundEffect::gym_crazyflie();
        let (weight, thrust) = weight_and_thrust_at_95_percent();
        let h = ge.equilibrium_height(weight, thrust).unwrap();
        // q = 1/0.95^2 exactly up to roundoff, so h* = (r/4) sqrt(C/(1/0.9025 - 1)).
        let by_hand = 0.25 * 0.0231 * (11.37_f64 / (1.0 / 0.9025 - 1.0)).sqrt();
        eprintln!(
            "gym h* = {h} m (by hand {by_hand} m), clip {} m",
            ge.clip_height()
        );
        assert!((h - by_hand).abs() < 1e-15, "{h} {by_hand}");
        assert!((h - 0.059_25).abs() < 5e-5, "{h}");
        let residual = ge.factor(h) * 4.0 * thrust - weight;
        assert!(residual.abs() < 1e-15, "{residual}");
        // Above h* the rotors sink, below it they climb: a stable equilibrium.
        assert!(ge.factor(h * 1.01) * 4.0 * thrust < weight);
        assert!(ge.factor(h * 0.99) * 4.0 * thrust > weight);
    }

    #[test]
    fn with_the_unrounded_urdf_values_the_gym_equilibrium_is_the_issues_59_3_mm() {
        // The issue's 59.3 mm comes from the urdf's own r and C; the rounded
        // 0.0231 m and 11.37 give 59.25 mm (previous test).
        let r = GYM_URDF_ROTOR_RADIUS;
        let c = GYM_URDF_COEFFICIENT;
        let clip = 0.25 * r * (15.0 * c / 4.0).sqrt();
        let ge = GroundEffect::new(GroundEffectModel::Gym { coefficient: c }, r, clip).unwrap();
        let (weight, thrust) = weight_and_thrust_at_95_percent();
        let h = ge.equilibrium_height(weight, thrust).unwrap();
        eprintln!("gym h* with the urdf values = {h} m");
        assert!((h - 0.059_33).abs() < 5e-6, "{h}");
    }

    #[test]
    fn cheeseman_bennett_equilibrium_at_95_percent_of_hover_is_18_5_mm() {
        let ge = GroundEffect::cheeseman_bennett_crazyflie();
        let (weight, thrust) = weight_and_thrust_at_95_percent();
        let h = ge.equilibrium_height(weight, thrust).unwrap();
        // 1/(1 - rho^2) = 1/0.95^2: rho^2 = 0.0975, h* = (r/4)/sqrt(0.0975).
        let by_hand = 0.25 * 0.0231 / 0.0975_f64.sqrt();
        eprintln!("Cheeseman-Bennett h* = {h} m (by hand {by_hand} m)");
        assert!((h - by_hand).abs() < 1e-15, "{h} {by_hand}");
        assert!((h - 0.018_495).abs() < 1e-6, "{h}");
        let residual = ge.factor(h) * 4.0 * thrust - weight;
        assert!(residual.abs() < 1e-15, "{residual}");
    }

    #[test]
    fn the_factor_is_one_far_away_monotone_and_finite_at_and_below_the_clip() {
        for ge in [
            GroundEffect::gym_crazyflie(),
            GroundEffect::cheeseman_bennett_crazyflie(),
        ] {
            assert_eq!(ge.factor(f64::INFINITY), 1.0);
            assert!((ge.factor(100.0) - 1.0) < 1e-6);
            let mut previous = f64::INFINITY;
            for k in 0..2_000 {
                let h = 1e-4 * k as f64;
                let f = ge.factor(h);
                assert!(f.is_finite() && f >= 1.0 && f <= previous, "{h}: {f}");
                previous = f;
            }
            let at_clip = ge.factor(ge.clip_height());
            for h in [-1.0, 0.0, 1e-9, f64::NAN, f64::NEG_INFINITY] {
                assert_eq!(ge.factor(h), at_clip, "{h}");
            }
        }
        // The gym clip is where C rho^2 = 4/15 (their construction).
        let gym = GroundEffect::gym_crazyflie();
        assert!((gym.factor(gym.clip_height()) - (1.0 + 4.0 / 15.0)).abs() < 1e-14);
        assert!(
            (gym.clip_height() - 0.037_71).abs() < 1e-5,
            "{}",
            gym.clip_height()
        );
        let cb = GroundEffect::cheeseman_bennett_crazyflie();
        assert!((cb.factor(cb.clip_height()) - 4.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn no_equilibrium_when_the_rotors_alone_lift_the_weight_or_it_lies_below_the_clip() {
        let ge = GroundEffect::gym_crazyflie();
        assert_eq!(ge.equilibrium_height(1.0, 0.25), None);
        assert_eq!(ge.equilibrium_height(1.0, 0.3), None);
        // q = 2: h* = (r/4) sqrt(C) = 19.5 mm, below the 37.7 mm clip.
        assert_eq!(ge.equilibrium_height(2.0, 0.25), None);
    }

    #[test]
    fn a_level_hover_at_95_percent_with_a_little_drag_settles_at_the_equilibrium_height() {
        // 1-D: m zdot' = m g - k(h) 4 T - c zdot (NED, ground at z = 0, h = -z),
        // from 0.1 m at rest, linear body drag c = 0.05 N s/m (decay c/(2m) = 0.93/s).
        use crate::environment::drag::Drag;
        let p = VehicleParams::default();
        let layout = RotorLayout::of(&p);
        let (weight, thrust) = weight_and_thrust_at_95_percent();
        let drag = Drag {
            body_linear: [0.0, 0.0, 0.05],
            ..Drag::NONE
        };
        for ge in [
            GroundEffect::gym_crazyflie(),
            GroundEffect::cheeseman_bennett_crazyflie(),
        ] {
            let target = ge.equilibrium_height(weight, thrust).unwrap();
            let accel = |z: f64, vz: f64| {
                let heights = hub_heights(
                    0.0,
                    &Vector3::new(0.0, 0.0, z),
                    &Matrix3::identity(),
                    &layout,
                );
                let lift: f64 = ge.factors(&heights).iter().map(|k| k * thrust).sum();
                let d = drag.body_force(&Vector3::new(0.0, 0.0, vz)).z;
                (weight - lift + d) / p.mass
            };
            let (mut z, mut vz, h) = (-0.1, 0.0, 1e-3);
            for _ in 0..60_000 {
                let (k1z, k1v) = (vz, accel(z, vz));
                let (k2z, k2v) = (
                    vz + 0.5 * h * k1v,
                    accel(z + 0.5 * h * k1z, vz + 0.5 * h * k1v),
                );
                let (k3z, k3v) = (
                    vz + 0.5 * h * k2v,
                    accel(z + 0.5 * h * k2z, vz + 0.5 * h * k2v),
                );
                let (k4z, k4v) = (vz + h * k3v, accel(z + h * k3z, vz + h * k3v));
                z += h / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
                vz += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            }
            let error = (-z - target).abs();
            eprintln!(
                "settled at {} m after 60 s, h* = {target} m, error {error:e} m",
                -z
            );
            assert!(error < 1e-12, "{error}"); // issue: 1e-9; measured 7e-18 and 2e-17
        }
    }

    #[test]
    fn hub_heights_follow_the_tilt_of_each_arm() {
        let p = VehicleParams::default();
        let layout = RotorLayout::of(&p);
        let at = Vector3::new(1.0, 2.0, 0.45);
        assert_eq!(
            hub_heights(0.5, &at, &Matrix3::identity(), &layout),
            [0.5 - 0.45; 4]
        );
        // Rolled +90 degrees about e1: body e2 (starboard) points down (inertial +z),
        // so the starboard rotors 1 and 4 (y = +a) sit a lower, 2 and 3 a higher.
        let roll = Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0);
        let a = p.arm_length / 2f64.sqrt();
        let h = hub_heights(0.5, &at, &roll, &layout);
        let base = 0.5 - 0.45;
        for (hi, expected) in h.iter().zip([base - a, base + a, base + a, base - a]) {
            assert!((hi - expected).abs() < 1e-15, "{h:?}");
        }
    }

    #[test]
    fn out_of_range_parameters_are_refused() {
        let cb = GroundEffectModel::CheesemanBennett;
        let gym = GroundEffectModel::Gym { coefficient: 11.37 };
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                GroundEffect::new(gym, r, 0.05),
                Err(GroundEffectError::Radius(_))
            ));
        }
        assert!(GroundEffect::new(cb, 0.02, 0.005).is_err());
        assert!(GroundEffect::new(cb, 0.02, 0.0051).is_ok());
        assert!(GroundEffect::new(gym, 0.02, 0.0).is_err());
        assert!(GroundEffect::new(gym, 0.02, f64::NAN).is_err());
        for c in [0.0, -1.0, f64::NAN] {
            assert!(matches!(
                GroundEffect::new(GroundEffectModel::Gym { coefficient: c }, 0.02, 0.01),
                Err(GroundEffectError::Coefficient(_))
            ));
        }
    }
}
