//! The control-law interface: what a closed loop asks of the law that
//! flies it, and the registry that names every law.
//!
//! A law maps the vehicle's state and one sample of the reference
//! ([`Flat`]) to an [`Actuation`]: a collective thrust and a body moment
//! ([`Wrench`]), which the loop around it mixes into rotor speeds, or the
//! rotor speeds themselves (a law with a mixer of its own, such as a
//! flight controller's power distribution). The loop holds the speeds
//! between updates and lags them through the motors (`flight.rs`). What
//! it shows at an output sample ([`LawSample`]) is asked separately, so
//! that a law with memory (integrators, filters) is not advanced by a
//! sample.
//!
//! The laws are one enum, [`Law`], written by [`control_laws!`] from one
//! line per law (in `control/mod.rs`): a closed-loop step dispatches by a
//! `match` the compiler inlines, not through a vtable. Adding a law: its
//! own file `crates/sim/src/control/<law>.rs` (declared by a `pub mod`
//! line beside it) with a type that implements [`ControlLaw`], and one
//! line in the registry; the scenario reader takes its name, gains and
//! settings from the trait (see `docs/controllers.md`).

use nalgebra::{Matrix3, Vector3};

use super::geometric::Flat;
use super::mixer::Mixed;
use crate::dynamics::Wrench;
use crate::params::VehicleParams;
use crate::state::State;

/// What a law shows at an output sample: the columns of the CSV and the
/// plots that every tracking law has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawSample {
    /// Desired attitude Rd at the sample's state and time (body to inertial).
    pub desired_rotation: Matrix3<f64>,
    /// Position error `ex = x - xd`, m, inertial NED.
    pub position_error: Vector3<f64>,
    /// Attitude error `eR`, dimensionless, body.
    pub attitude_error: Vector3<f64>,
}

/// What a law commands at an update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Actuation {
    /// A collective thrust and body moment, for the loop's mixer.
    Wrench(Wrench),
    /// Rotor speeds chosen by the law itself, within the rotor limits;
    /// `saturated` marks the rotors it held at a limit.
    Rotors(Mixed),
}

/// How many values a gain or setting has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axes {
    /// One value.
    One,
    /// One per axis (x, y, z; or roll, pitch, yaw).
    Three,
}

/// A gain or setting a `[controller]` table may set: its name (its key in
/// the table) and its shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Gain {
    /// Its key in `[controller]`.
    pub name: &'static str,
    /// One value or one per axis.
    pub axes: Axes,
}

impl Gain {
    /// A one-value gain named `name`.
    pub const fn one(name: &'static str) -> Gain {
        Gain {
            name,
            axes: Axes::One,
        }
    }

    /// A three-axis gain named `name`.
    pub const fn three(name: &'static str) -> Gain {
        Gain {
            name,
            axes: Axes::Three,
        }
    }
}

/// The values a gain or setting accepts besides being finite: from `min`
/// to `max`, inclusive, in `unit`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainBound {
    /// Lowest value.
    pub min: f64,
    /// Highest value.
    pub max: f64,
    /// Unit, as a message prints it after a number ("Hz").
    pub unit: &'static str,
}

/// A control law: a command from the state and the reference, and what
/// it shows at a sample. Pure apart from its own memory: no I/O, no
/// allocation.
pub trait ControlLaw: std::fmt::Debug + Clone + PartialEq {
    /// The `[controller] type` that names the law.
    const NAME: &'static str;

    /// The gains a `[controller]` table may set, with their shapes.
    const GAINS: &'static [Gain];

    /// Settings of the loop around the law (a flight controller's sensor
    /// filters, its motor map) a `[controller]` table may set, read and
    /// written as gains are.
    const SETTINGS: &'static [Gain] = &[];

    /// The only update rate the law runs at, Hz, where it has one (a
    /// flight controller's main loop, whose inner loops count its ticks);
    /// `None`: any rate the run chooses, or continuous.
    const RATE: Option<u32> = None;

    /// The senses the vehicle's rotors must turn in for the law's mixer,
    /// where it has its own (a flight controller's power distribution);
    /// `None`: the law mixes for any.
    const SPIN: Option<crate::params::RotorSpin> = None;

    /// The law's inner loops and their rates, where it has several (a
    /// flight controller's), for the run's summary.
    const LOOPS: Option<&'static str> = None;

    /// What gain or setting `name` accepts besides a finite value; `None`:
    /// any finite value.
    fn gain_bound(_name: &str) -> Option<GainBound> {
        None
    }

    /// The law with its default gains for a vehicle of `params`.
    fn default_for(params: &VehicleParams) -> Self;

    /// Gain or setting `name` (one of [`ControlLaw::GAINS`] or
    /// [`ControlLaw::SETTINGS`]), per axis; a one-value gain as three equal
    /// values.
    fn gain(&self, name: &str) -> Option<Vector3<f64>>;

    /// Sets gain or setting `name` (a one-value one takes `value.x`); false
    /// where the law has no such gain.
    fn set_gain(&mut self, name: &str, value: Vector3<f64>) -> bool;

    /// What the law commands at `state` for the reference sample
    /// `reference`: a collective thrust (N, along body `-e3`) and body
    /// moment (N m), or rotor speeds (rpm).
    fn command(&mut self, params: &VehicleParams, state: &State, reference: &Flat) -> Actuation;

    /// What the law shows at `state` for `reference`, without advancing
    /// any memory it has.
    fn sample(&self, params: &VehicleParams, state: &State, reference: &Flat) -> LawSample;

    /// How many updates so far the law's own mixer had to cap (a flight
    /// controller's power distribution); `None` for a law the loop mixes.
    fn capped_updates(&self) -> Option<u64> {
        None
    }
}

/// Writes [`Law`], the enum of every law, and its dispatch, from one line
/// per law: `Variant(path::Type),` with a doc comment.
macro_rules! control_laws {
    ($($(#[$doc:meta])* $variant:ident($law:ty),)+) => {

        /// The law a closed loop flies: one variant per registered law.
        #[derive(Debug, Clone, PartialEq)]
        // One law per flight, held by value so that a step reaches it
        // without a pointer: its size (a firmware controller's filters and
        // memory, under 2 kB) costs nothing per step.
        #[allow(clippy::large_enum_variant)]
        pub enum Law {
            $($(#[$doc])* $variant($law),)+
        }

        impl Law {
            /// Every law's `[controller] type`, in the registry's order.
            pub const NAMES: &'static [&'static str] =
                &[$(<$law as $crate::control::law::ControlLaw>::NAME),+];

            /// The only update rate the law runs at, Hz, if it has one
            /// ([`ControlLaw::RATE`](crate::control::law::ControlLaw::RATE)).
            pub fn rate(&self) -> Option<u32> {
                use $crate::control::law::ControlLaw;
                match self {
                    $(Law::$variant(_) => <$law>::RATE,)+
                }
            }

            /// The rotor spin the law's own mixer needs, if it has one
            /// ([`ControlLaw::SPIN`](crate::control::law::ControlLaw::SPIN)).
            pub fn spin(&self) -> Option<$crate::params::RotorSpin> {
                use $crate::control::law::ControlLaw;
                match self {
                    $(Law::$variant(_) => <$law>::SPIN,)+
                }
            }

            /// Its inner loops and their rates, where it has several
            /// ([`ControlLaw::LOOPS`](crate::control::law::ControlLaw::LOOPS)).
            pub fn loops(&self) -> Option<&'static str> {
                use $crate::control::law::ControlLaw;
                match self {
                    $(Law::$variant(_) => <$law>::LOOPS,)+
                }
            }

            /// Updates its own mixer capped so far, where it has one
            /// ([`ControlLaw::capped_updates`](crate::control::law::ControlLaw::capped_updates)).
            pub fn capped_updates(&self) -> Option<u64> {
                use $crate::control::law::ControlLaw;
                match self {
                    $(Law::$variant(law) => law.capped_updates(),)+
                }
            }

            /// The law named `name` with its default gains for `params`.
            pub fn default_named(
                name: &str,
                params: &$crate::params::VehicleParams,
            ) -> Option<Law> {
                use $crate::control::law::ControlLaw;
                $(if name == <$law>::NAME {
                    return Some(Law::$variant(<$law>::default_for(params)));
                })+
                None
            }

            /// Its `[controller] type`.
            pub fn name(&self) -> &'static str {
                use $crate::control::law::ControlLaw;
                match self {
                    $(Law::$variant(_) => <$law>::NAME,)+
                }
            }

            /// The gains a `[controller]` table may set.
            pub fn gains(&self) -> &'static [$crate::control::law::Gain] {
                use $crate::control::law::ControlLaw;
                match self {
                    $(Law::$variant(_) => <$law>::GAINS,)+
                }
            }

            /// The settings of the loop around the law a `[controller]`
            /// table may set.
            pub fn settings(&self) -> &'static [$crate::control::law::Gain] {
                use $crate::control::law::ControlLaw;
                match self {
                    $(Law::$variant(_) => <$law>::SETTINGS,)+
                }
            }

            /// What gain or setting `name` accepts besides a finite value.
            pub fn gain_bound(&self, name: &str) -> Option<$crate::control::law::GainBound> {
                use $crate::control::law::ControlLaw;
                match self {
                    $(Law::$variant(_) => <$law>::gain_bound(name),)+
                }
            }

            /// Gain `name`, per axis ([`ControlLaw::gain`](crate::control::law::ControlLaw::gain)).
            pub fn gain(&self, name: &str) -> Option<nalgebra::Vector3<f64>> {
                use $crate::control::law::ControlLaw;
                match self {
                    $(Law::$variant(law) => law.gain(name),)+
                }
            }

            /// Sets gain `name`; false where the law has none of that name.
            pub fn set_gain(&mut self, name: &str, value: nalgebra::Vector3<f64>) -> bool {
                use $crate::control::law::ControlLaw;
                match self {
                    $(Law::$variant(law) => law.set_gain(name, value),)+
                }
            }

            /// The law's command ([`ControlLaw::command`](crate::control::law::ControlLaw::command)).
            #[inline]
            pub fn command(
                &mut self,
                params: &$crate::params::VehicleParams,
                state: &$crate::state::State,
                reference: &$crate::control::Flat,
            ) -> $crate::control::law::Actuation {
                use $crate::control::law::ControlLaw;
                match self {
                    $(Law::$variant(law) => law.command(params, state, reference),)+
                }
            }

            /// What the law shows ([`ControlLaw::sample`](crate::control::law::ControlLaw::sample)).
            pub fn sample(
                &self,
                params: &$crate::params::VehicleParams,
                state: &$crate::state::State,
                reference: &$crate::control::Flat,
            ) -> $crate::control::law::LawSample {
                use $crate::control::law::ControlLaw;
                match self {
                    $(Law::$variant(law) => law.sample(params, state, reference),)+
                }
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::super::{GeometricGains, Law, geometric};
    use super::Actuation;
    use crate::control::Flat;
    use crate::params::VehicleParams;
    use crate::state::State;
    use nalgebra::Vector3;

    #[test]
    fn the_registry_names_builds_and_dispatches_each_law() {
        let p = VehicleParams::default();
        assert_eq!(Law::NAMES.first(), Some(&"geometric"));
        assert_eq!(Law::default_named("pid", &p), None);
        let mut law = Law::default_named("geometric", &p).unwrap();
        assert_eq!(law, Law::Geometric(GeometricGains::default_for(&p)));
        assert_eq!(law.name(), "geometric");
        let names: Vec<_> = law.gains().iter().map(|g| (g.name, g.axes)).collect();
        let three = super::Axes::Three;
        assert_eq!(
            names,
            [("kx", three), ("kv", three), ("kr", three), ("kw", three)]
        );
        assert!(law.settings().is_empty() && law.gain_bound("kx").is_none());
        let kx = Vector3::new(0.1, 0.2, 0.3);
        assert!(law.set_gain("kx", kx));
        assert!(!law.set_gain("ki", kx));
        assert_eq!((law.gain("kx"), law.gain("ki")), (Some(kx), None));
        let mut gains = GeometricGains::default_for(&p);
        gains.kx = kx;
        assert_eq!(law, Law::Geometric(gains));
        // Through the enum: the geometric law's own command and figures.
        let mut state = State::at_rest();
        state.position = Vector3::new(0.1, -0.2, -0.9);
        state.body_rate = Vector3::new(0.3, 0.1, -0.2);
        let flat = Flat::hold(Vector3::new(0.0, 0.0, -1.0), 0.4);
        let direct = geometric(&p, &gains, &state, &flat);
        let wrench = Actuation::Wrench(direct.wrench());
        assert_eq!(law.command(&p, &state, &flat), wrench);
        assert_eq!(law.rate(), None);
        let shown = law.sample(&p, &state, &flat);
        assert_eq!(shown.desired_rotation, direct.desired);
        assert_eq!(shown.position_error, direct.errors.position);
        assert_eq!(shown.attitude_error, direct.errors.attitude);
    }

    #[test]
    fn every_law_s_default_gains_and_settings_lie_within_their_bounds() {
        let p = VehicleParams::default();
        let mut bounded = 0;
        for name in Law::NAMES {
            let law = Law::default_named(name, &p).unwrap();
            for gain in law.gains().iter().chain(law.settings()) {
                let value = law.gain(gain.name).unwrap();
                let Some(bound) = law.gain_bound(gain.name) else {
                    continue;
                };
                bounded += 1;
                for v in value.iter() {
                    assert!(
                        (bound.min..=bound.max).contains(v),
                        "{name}.{}: {v} outside {}..{}",
                        gain.name,
                        bound.min,
                        bound.max
                    );
                }
            }
            if name.starts_with("crazyflie-") {
                // A firmware law's every gain has a bound: finite in f32.
                for gain in law.gains() {
                    let bound = law.gain_bound(gain.name).expect(gain.name);
                    assert!(bound.max <= f64::from(f32::MAX) && bound.min >= 0.0);
                }
            }
        }
        assert!(bounded > 100, "{bounded}");
    }
}
