//! The environment in a run: the right-hand side it adds, per stage.
//!
//! With rotor speeds `Omega_i` (rpm) from the run's rotor source (the
//! commanded speeds open loop; the controller's mixed, possibly lagged,
//! speeds closed loop: the controller mixes as if every rotor were
//! healthy and out of ground effect, and the environment scales after it),
//! the efficiency `e_i` in force ([`super::failure`]) and the ground-effect
//! factor `k_i = k(h_i)` of hub i's height above the ground
//! ([`super::ground_effect`]; a tilted rotor uses its own hub's height):
//!
//! - thrust `T_i = c_T Omega_i^2 e_i k_i`, along body `-e3`;
//! - reaction moment `M_i = c_M Omega_i^2 e_i`: ground effect does not
//!   touch it (as in gym-pybullet-drones, whose `_groundEffect` adds a
//!   force only);
//! - torque `sum r_i x (-T_i e3) + s_i M_i e3`, as without the environment;
//! - drag ([`super::drag`]) at the airspeed `v_b = R^T (v - wind)`: rotor
//!   H-forces at the hubs, each scaled by its rotor's efficiency (a lost
//!   propeller makes no H-force: the drag model is given `e_i Omega_i`,
//!   and H is linear in `|Omega|`), body drag, and their moment;
//! - ground contact ([`super::contact`]) at the four hubs and the centre,
//!   inertial force and body moment.
//!
//! The wind acts only through drag: without `drag` a wind changes nothing
//! in the motion (it is still reported in the samples). Drag and contact
//! forces enter the translational equation as an inertial force besides
//! thrust and gravity ([`crate::integrator::Forcing::load_at`]); a
//! step asks for it through [`super::hooks::Hooks`].

use nalgebra::Vector3;

use super::contact::{ContactWrench, contact_points};
use super::drag::airspeed_body;
use super::ground_effect::hub_heights;
use super::gusts::Gusts;
use super::wind::WindError;
use super::{Environment, EnvironmentSample};
use crate::dynamics::Wrench;
use crate::params::VehicleParams;
use crate::rotors::RotorLayout;
use crate::state::State;

pub use super::hooks::{HeldSpeeds, RotorSpeeds};

/// The environment of one run, ready to evaluate.
#[derive(Debug, Clone)]
pub struct Surroundings {
    environment: Environment,
    params: VehicleParams,
    layout: RotorLayout,
    points: [Vector3<f64>; 5],
    gusts: Option<Gusts>,
    /// Efficiencies in force over the piece being stepped.
    efficiency: [f64; 4],
}

impl Surroundings {
    /// The environment `environment` of a vehicle with `params`. Fails
    /// only on turbulence parameters out of range (scenario readers check
    /// them first).
    pub fn new(environment: &Environment, params: &VehicleParams) -> Result<Self, WindError> {
        let layout = RotorLayout::of(params);
        let turbulence = environment
            .wind
            .as_ref()
            .and_then(|w| w.turbulence.as_ref());
        let gusts = turbulence.map(Gusts::new).transpose()?;
        let efficiency = environment
            .health
            .as_ref()
            .map_or([1.0; 4], |h| h.efficiency_at(0.0));
        Ok(Surroundings {
            environment: environment.clone(),
            params: *params,
            layout,
            points: contact_points(&layout),
            gusts,
            efficiency,
        })
    }

    /// The environment itself.
    pub fn environment(&self) -> &Environment {
        &self.environment
    }

    /// The next efficiency change strictly after `t` and before `end`.
    pub fn health_change_in(&self, t: f64, end: f64) -> Option<f64> {
        let health = self.environment.health.as_ref()?;
        health.next_change_after(t).filter(|&c| c < end)
    }

    /// Sets the efficiencies in force from `t` on (until the next change).
    pub fn set_efficiency_at(&mut self, t: f64) {
        if let Some(health) = &self.environment.health {
            self.efficiency = health.efficiency_at(t);
        }
    }

    /// The wind at time `t`, m/s, NED (zero in still air).
    pub fn wind_at(&mut self, t: f64) -> Vector3<f64> {
        let Some(wind) = &self.environment.wind else {
            return Vector3::zeros();
        };
        match &mut self.gusts {
            Some(gusts) => gusts.wind(&wind.mean, t),
            None => wind.mean.at(t),
        }
    }

    /// Forgets what no time from `t` on needs (the turbulence window).
    pub fn committed(&mut self, t: f64) {
        if let Some(gusts) = &mut self.gusts {
            gusts.forget_before(t);
        }
    }

    /// True where some contact point lies below the ground (`z > z_g`).
    pub fn touching(&self, state: &State) -> bool {
        let Some(ground) = &self.environment.ground else {
            return false;
        };
        self.points
            .iter()
            .any(|r| (state.position + state.rotation * r).z > ground.height)
    }

    /// Ground-effect factors of the four rotors at `state` (1 without a
    /// ground or a ground effect).
    pub fn ground_effect(&self, state: &State) -> [f64; 4] {
        match (&self.environment.ground, &self.environment.ground_effect) {
            (Some(ground), Some(effect)) => effect.factors(&hub_heights(
                ground.height,
                &state.position,
                &state.rotation,
                &self.layout,
            )),
            _ => [1.0; 4],
        }
    }

    /// The contact wrench at `state` (zero without a ground).
    pub fn contact(&self, state: &State) -> ContactWrench {
        match &self.environment.ground {
            Some(ground) => ground.contact.wrench(ground.height, state, &self.points),
            None => ContactWrench {
                force: Vector3::zeros(),
                moment: Vector3::zeros(),
            },
        }
    }

    /// True where the right-hand side depends on the state (anything but
    /// a rotor failure schedule alone).
    pub fn depends_on_state(&self) -> bool {
        let e = &self.environment;
        e.ground.is_some() || e.drag.is_some()
    }

    /// The wrench and the inertial force (drag and contact, N, NED) at time
    /// `t` and `state` with rotors at `rpm` (module docs).
    pub fn load(&mut self, t: f64, rpm: &[f64; 4], state: &State) -> (Wrench, Vector3<f64>) {
        let ge = self.ground_effect(state);
        let (p, layout) = (&self.params, &self.layout);
        let mut thrust_total = 0.0;
        let mut torque = Vector3::zeros();
        for i in 0..4 {
            let omega2 = rpm[i] * rpm[i];
            let thrust = p.thrust_coefficient * omega2 * self.efficiency[i] * ge[i];
            let moment = p.moment_coefficient * omega2 * self.efficiency[i];
            thrust_total += thrust;
            torque += layout.positions[i].cross(&Vector3::new(0.0, 0.0, -thrust));
            torque.z += layout.spin_signs[i] * moment;
        }
        let mut force = Vector3::zeros();
        if let Some(drag) = self.environment.drag {
            let wind = self.wind_at(t);
            let airspeed = airspeed_body(&state.rotation, &state.velocity, &wind);
            let spinning = std::array::from_fn(|i| rpm[i] * self.efficiency[i]);
            let d = drag.wrench(&self.layout, &spinning, &airspeed, &state.body_rate);
            force += state.rotation * d.force;
            torque += d.moment;
        }
        if self.environment.ground.is_some() {
            let c = self.contact(state);
            force += c.force;
            torque += c.moment;
        }
        let wrench = Wrench {
            thrust_total,
            torque,
        };
        (wrench, force)
    }

    /// What a sample at time `t` and `state` shows (efficiencies of the
    /// schedule at `t` itself).
    pub fn sample(&mut self, t: f64, state: &State) -> EnvironmentSample {
        let efficiency = self
            .environment
            .health
            .as_ref()
            .map_or([1.0; 4], |h| h.efficiency_at(t));
        EnvironmentSample {
            wind: self.wind_at(t),
            efficiency,
            ground_effect: self.ground_effect(state),
            contact_force: self.contact(state).force,
            height: self
                .environment
                .ground
                .as_ref()
                .map(|g| g.height - state.position.z),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::contact::GroundContact;
    use crate::environment::drag::Drag;
    use crate::environment::failure::RotorHealth;
    use crate::environment::ground_effect::GroundEffect;
    use crate::environment::wind::MeanWind;
    use crate::environment::{Ground, Wind};

    const RPM: [f64; 4] = [15_000.0, 14_000.0, 15_500.0, 14_200.0];

    fn moving() -> State {
        let mut s = State::at_rest();
        s.position = Vector3::new(0.1, 0.2, 0.45);
        s.velocity = Vector3::new(1.0, -0.5, 0.2);
        s.body_rate = Vector3::new(0.3, -0.1, 0.7);
        s
    }

    fn surroundings(env: Environment) -> Surroundings {
        Surroundings::new(&env, &VehicleParams::default()).unwrap()
    }

    #[test]
    fn healthy_rotors_out_of_ground_effect_give_the_plain_wrench_bit_for_bit() {
        let p = VehicleParams::default();
        let mut s = surroundings(Environment {
            health: Some(RotorHealth::healthy()),
            ..Environment::default()
        });
        let (wrench, force) = s.load(0.3, &RPM, &moving());
        assert_eq!(wrench, Wrench::from_rotors(&p, &RotorLayout::of(&p), &RPM));
        assert_eq!(force, Vector3::zeros());
    }

    #[test]
    fn ground_effect_scales_each_thrust_and_leaves_the_reaction_moments() {
        let p = VehicleParams::default();
        let effect = GroundEffect::gym_crazyflie();
        let mut s = surroundings(Environment {
            ground: Some(Ground {
                height: 0.5,
                contact: GroundContact::CRAZYFLIE,
            }),
            ground_effect: Some(effect),
            ..Environment::default()
        });
        let state = moving(); // level, 5 cm above the ground: every hub at 0.05 m
        let k = effect.factor(0.5 - 0.45);
        assert!(k > 1.1);
        let (wrench, _) = s.load(0.0, &RPM, &state);
        let plain = Wrench::from_rotors(&p, &RotorLayout::of(&p), &RPM);
        assert!((wrench.thrust_total - k * plain.thrust_total).abs() < 1e-15);
        // Roll and pitch scale with the thrusts; yaw is the moments alone.
        assert!((wrench.torque.x - k * plain.torque.x).abs() < 1e-17);
        assert!((wrench.torque.y - k * plain.torque.y).abs() < 1e-17);
        assert_eq!(wrench.torque.z, plain.torque.z);
        assert_eq!(s.sample(0.0, &state).ground_effect, [k; 4]);
    }

    #[test]
    fn wind_acts_only_through_drag() {
        let wind = Some(Wind {
            mean: MeanWind::Constant(Vector3::new(3.0, 0.0, 0.0)),
            turbulence: None,
        });
        let state = moving();
        let mut calm = surroundings(Environment::default());
        let mut windy = surroundings(Environment {
            wind: wind.clone(),
            ..Environment::default()
        });
        assert_eq!(windy.load(0.0, &RPM, &state), calm.load(0.0, &RPM, &state));
        assert_eq!(windy.sample(0.0, &state).wind, Vector3::new(3.0, 0.0, 0.0));
        // With drag, a wind equal to the body's velocity leaves only the
        // rotation's part of the rotor drag, and body drag none.
        let mut with_drag = surroundings(Environment {
            drag: Some(Drag {
                body_linear: [0.01; 3],
                ..Drag::CRAZYFLIE_ROTORS
            }),
            wind: Some(Wind {
                mean: MeanWind::Constant(state.velocity),
                turbulence: None,
            }),
            ..Environment::default()
        });
        let (_, force) = with_drag.load(0.0, &RPM, &state);
        let still = State {
            velocity: Vector3::zeros(),
            ..state
        };
        let mut no_wind = surroundings(Environment {
            drag: with_drag.environment().drag,
            ..Environment::default()
        });
        let (_, expected) = no_wind.load(0.0, &RPM, &still);
        assert!((force - expected).norm() < 1e-18, "{force} {expected}");
    }

    #[test]
    fn a_lost_rotor_makes_no_h_force() {
        let state = moving();
        let drag = Some(Drag::CRAZYFLIE_ROTORS);
        let mut lost = surroundings(Environment {
            drag,
            health: Some(RotorHealth::rotor_lost_at(2, 0.0).unwrap()),
            ..Environment::default()
        });
        let mut stopped = surroundings(Environment {
            drag,
            ..Environment::default()
        });
        let off = [RPM[0], 0.0, RPM[2], RPM[3]];
        assert_eq!(
            lost.load(0.0, &RPM, &state),
            stopped.load(0.0, &off, &state)
        );
    }
}
