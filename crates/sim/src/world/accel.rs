//! The accelerations of a rig's bodies at one stage state, and the taut
//! cables' tensions solved together there (the equations: `stages.rs`).

use nalgebra::Vector3;

use super::MAX_CABLES_PER_RIG;
use super::solve::solve;
use super::stages::{Bodies, Frame};
use crate::cable::{Cable, Phase, elastic_tension};
use crate::dynamics::Wrench;

type V3 = Vector3<f64>;

/// Per-cable geometry of one state: `r = xL - x`, `r' = vL - v`, `|r|`, `q`.
#[derive(Debug, Clone, Copy, Default)]
struct Geometry {
    rate: V3,
    distance: f64,
    q: V3,
}

/// The accelerations of every body at `state` under `wrenches` and, where
/// given, the extra forces on the vehicles and the loads (vehicle
/// translational into `acc_v`, angular into `alpha`; loads into `acc_l`)
/// and each cable's tension into `tensions`.
#[allow(clippy::too_many_arguments)]
pub(super) fn accelerations(
    frame: &Frame,
    state: &Bodies,
    wrenches: &[Wrench],
    extra: Option<(&[V3], &[V3])>,
    acc_v: &mut [V3],
    alpha: &mut [V3],
    acc_l: &mut [V3],
    tensions: &mut [f64; MAX_CABLES_PER_RIG],
) {
    // Specific forces other than gravity and the held tensions.
    for (i, (model, s)) in frame.models.iter().zip(&state.vehicles).enumerate() {
        let w = &wrenches[i];
        acc_v[i] = -(s.rotation.column(2) * (w.thrust_total / model.params.mass));
        alpha[i] = model.angular_acceleration(&s.body_rate, w);
    }
    acc_l.iter_mut().for_each(|a| *a = V3::zeros());
    if let Some((on_vehicles, on_loads)) = extra {
        for (i, model) in frame.models.iter().enumerate() {
            acc_v[i] += on_vehicles[i] / model.params.mass;
        }
        for (j, mass) in frame.load_masses.iter().enumerate() {
            acc_l[j] += on_loads[j] / *mass;
        }
    }
    let mut geometry = [Geometry::default(); MAX_CABLES_PER_RIG];
    let mut held = [0usize; MAX_CABLES_PER_RIG];
    let mut n = 0;
    for (c, link) in frame.links.iter().enumerate() {
        let (v, l) = (&state.vehicles[link.vehicle], &state.loads[link.load]);
        let r = l.position - v.position;
        let rate = l.velocity - v.velocity;
        let distance = r.norm();
        let q = r / distance;
        geometry[c] = Geometry { rate, distance, q };
        tensions[c] = 0.0;
        match link.law {
            Cable::Elastic { stiffness, damping } => {
                let t = elastic_tension(stiffness, damping, distance - link.length, q.dot(&rate));
                tensions[c] = t;
                acc_v[link.vehicle] += q * (t / frame.models[link.vehicle].params.mass);
                acc_l[link.load] -= q * (t / frame.load_masses[link.load]);
            }
            Cable::Inextensible if link.phase == Phase::Taut => {
                held[n] = c;
                n += 1;
            }
            Cable::Inextensible => {}
        }
    }
    if n > 0 {
        let mut a = [[0.0; MAX_CABLES_PER_RIG]; MAX_CABLES_PER_RIG];
        let mut b = [0.0; MAX_CABLES_PER_RIG];
        for (row, &c) in held[..n].iter().enumerate() {
            let (link, g) = (&frame.links[c], &geometry[c]);
            let relative = acc_l[link.load] - acc_v[link.vehicle];
            b[row] = g.rate.norm_squared() / g.distance + g.q.dot(&relative);
            for (col, &d) in held[..n].iter().enumerate() {
                let other = &frame.links[d];
                let mut weight = 0.0;
                if other.load == link.load {
                    weight += 1.0 / frame.load_masses[link.load];
                }
                if other.vehicle == link.vehicle {
                    weight += 1.0 / frame.models[link.vehicle].params.mass;
                }
                a[row][col] = if weight == 0.0 {
                    0.0
                } else {
                    g.q.dot(&geometry[d].q) * weight
                };
            }
        }
        solve(&mut a, &mut b, n);
        for (row, &c) in held[..n].iter().enumerate() {
            let (link, q, t) = (&frame.links[c], geometry[c].q, b[row]);
            tensions[c] = t;
            acc_v[link.vehicle] += q * (t / frame.models[link.vehicle].params.mass);
            acc_l[link.load] -= q * (t / frame.load_masses[link.load]);
        }
    }
    for a in acc_v.iter_mut().chain(acc_l.iter_mut()) {
        *a += frame.gravity;
    }
}
