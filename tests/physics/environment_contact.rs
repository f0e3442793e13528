//! Ground contact (issue 12, item 1) through `Simulation`: a drone at
//! rest on its arms, a drop that comes to rest, the mechanical energy
//! across contacts, and the first-contact instant against free fall.

use nalgebra::{Matrix3, Vector3};
use quadframe::sim::environment::Environment;
use quadframe::sim::environment::contact::GroundContact;
use quadframe::sim::{Sample, Simulation, State, VehicleParams};

use super::environment::{at_height, ground, run};
use super::samples;

/// Level, resting on its arms at the exact static equilibrium over a
/// ground at z = `g`: the four hubs and the centre sink alike by m g / (5 k).
fn resting(g: f64) -> State {
    let p = VehicleParams::default();
    at_height(g + p.mass * p.gravity / (5.0 * GroundContact::CRAZYFLIE.stiffness))
}

#[test]
fn resting_on_its_arms_with_rotors_off_stays_within_1e_9_m_over_60_s() {
    let start = resting(0.5);
    let env = Environment {
        ground: ground(0.5),
        ..Environment::default()
    };
    let spec = run(start, [0.0; 4], env, 60.0, 1e-3, 100);
    let worst = samples(&spec)
        .iter()
        .map(|s| (s.state.position - start.position).abs().max())
        .fold(0.0, f64::max);
    eprintln!("resting on its arms: worst displacement over 60 s {worst:e} m");
    assert!(worst < 1e-9, "{worst}");
}

/// Mechanical energy of a run on a ground at z = `g`: kinetic (both
/// kinds), gravity (-m g z, NED) and the contact springs, J.
fn energy(p: &VehicleParams, g: f64, s: &State) -> f64 {
    let a = p.arm_length / 2f64.sqrt();
    let points = [
        Vector3::new(a, a, 0.0),
        Vector3::new(a, -a, 0.0),
        Vector3::new(-a, -a, 0.0),
        Vector3::new(-a, a, 0.0),
        Vector3::zeros(),
    ];
    let k = GroundContact::CRAZYFLIE.stiffness;
    let spring: f64 = points
        .iter()
        .map(|r| (s.position + s.rotation * r).z - g)
        .filter(|&d| d > 0.0)
        .map(|d| 0.5 * k * d * d)
        .sum();
    let w = &s.body_rate;
    let rotational = 0.5 * w.dot(&(p.inertia_matrix() * w));
    0.5 * p.mass * s.velocity.norm_squared() + rotational - p.mass * p.gravity * s.position.z
        + spring
}

/// A drop from 1 m, rolled 0.2 rad and sliding at 0.3 m/s north.
fn dropped() -> State {
    let mut s = at_height(0.0);
    let r: f64 = 0.2;
    s.rotation = Matrix3::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
    s.velocity.x = 0.3;
    s
}

fn drop_env() -> Environment {
    Environment {
        ground: ground(1.0),
        ..Environment::default()
    }
}

#[test]
fn a_drop_from_1_m_comes_to_rest_level_on_its_arms() {
    let spec = run(dropped(), [0.0; 4], drop_env(), 4.0, 1e-4, 50);
    let mut sim = Simulation::new(&spec);
    let all: Vec<Sample> = sim.by_ref().map(Result::unwrap).collect();
    let last = all.last().unwrap().state;
    let rest = resting(1.0).position.z;
    let tilt = (1.0 - last.rotation[(2, 2)]).abs();
    let stats = sim.stats();
    eprintln!(
        "drop from 1 m: {} touchdowns, first at {:?} s; final z - rest {:e} m, speed {:e} m/s, \
         rate {:e} rad/s, tilt 1 - cos {tilt:e}",
        stats.touchdowns,
        stats.first_contact,
        last.position.z - rest,
        last.velocity.norm(),
        last.body_rate.norm()
    );
    assert!(stats.touchdowns >= 2, "it bounces: {}", stats.touchdowns);
    assert!(last.velocity.norm() < 1e-6 && last.body_rate.norm() < 1e-5);
    assert!(
        (last.position.z - rest).abs() < 1e-8,
        "{}",
        last.position.z - rest
    );
    assert!(tilt < 1e-9, "{tilt}");
}

#[test]
fn the_mechanical_energy_never_rises_across_a_contact_at_any_step() {
    // One step a sample (dt = 10 us at 100,000 fps). Free flight keeps the
    // energy to roundoff (RKMK4 is exact for free fall; the spin's energy
    // is kept to ~1e-16 relative a step); inside the contact the damper
    // and friction take energy out every step. The bound is a few ulp of
    // the 0.27 J in play.
    let p = VehicleParams::default();
    let spec = run(dropped(), [0.0; 4], drop_env(), 1.5, 1e-5, 100_000);
    let all = samples(&spec);
    let mut worst = f64::NEG_INFINITY;
    for pair in all.windows(2) {
        let rise = energy(&p, 1.0, &pair[1].state) - energy(&p, 1.0, &pair[0].state);
        worst = worst.max(rise);
    }
    let lost = energy(&p, 1.0, &all[0].state) - energy(&p, 1.0, &all.last().unwrap().state);
    eprintln!("drop: worst energy rise in one step {worst:e} J; lost in all {lost} J");
    assert!(worst < 1e-14, "{worst}");
    assert!(lost > 0.2, "{lost}");
}

#[test]
fn the_first_contact_instant_is_the_exact_free_fall_time_to_the_ground() {
    // Level, from rest, the hubs and the centre touch together when the
    // centre has fallen the 1 m: t = sqrt(2 / g). Free fall is exact under
    // RKMK4, and the bisection goes down to the last bit of the step.
    let p = VehicleParams::default();
    let spec = run(at_height(0.0), [0.0; 4], drop_env(), 0.5, 1e-3, 60);
    let mut sim = Simulation::new(&spec);
    for s in sim.by_ref() {
        s.unwrap();
    }
    let t = sim.stats().first_contact.expect("it lands");
    let exact = (2.0 / p.gravity).sqrt();
    eprintln!(
        "first contact at {t} s, exact {exact} s, error {:e}",
        t - exact
    );
    assert!((t - exact).abs() < 1e-12, "{t} {exact}");
}

#[test]
fn every_scheme_finds_the_contact_and_brings_the_drop_to_rest() {
    // Lie-Euler and LGVI through the environment too (LGVI takes the
    // start-of-step wrench for both half kicks of a state-dependent
    // forcing, so both are first order in the contact force): they land at
    // the free-fall instant to the bisection's resolution, and settle.
    use quadframe::sim::Integrator;
    let p = VehicleParams::default();
    for integrator in [Integrator::LieEuler, Integrator::Lgvi] {
        let mut spec = run(at_height(0.0), [0.0; 4], drop_env(), 3.0, 1e-4, 50);
        spec.integrator = integrator;
        let mut sim = Simulation::new(&spec);
        let last = sim.by_ref().map(Result::unwrap).last().unwrap();
        let t = sim.stats().first_contact.unwrap();
        let exact = (2.0 / p.gravity).sqrt();
        eprintln!(
            "{integrator}: first contact {t} s (exact {exact}), final speed {:e}",
            last.state.velocity.norm()
        );
        // Lie-Euler's position is first order in free fall: g h t / 2 = 2e-4 m late.
        assert!((t - exact).abs() < 1e-3, "{integrator}: {t}");
        assert!(last.state.velocity.norm() < 1e-6, "{integrator}");
    }
}
