//! The slack-to-taut jerk of a rig: perfectly inelastic impulses along
//! the cables, solved together so that every taut cable's `q.(vL - v)` is
//! zero after. With impulse `P_c >= 0` along `q_c` (on the drone `+P q`,
//! on the load `-P q`), `q_c.(vL+ - v+) = 0` for every cable of the taut
//! set is the system `sum_c' A_cc' P_c' = q_c.(vL - v)` with the matrix
//! `A` of the tensions ([`super::stages`]). For one cable it is
//! [`crate::cable::jerk`]: `P = mu q.(vL - v)`, momentum conserved,
//! `mu (q.(vL - v))^2 / 2` of energy lost. An impulse that comes out
//! negative would push: that cable leaves the set (an already taut one
//! goes slack) and the rest is solved again.

use nalgebra::Vector3;

use super::MAX_CABLES_PER_RIG;
use super::stages::{Bodies, Link, solve};
use crate::cable::{Cable, Phase};
use crate::dynamics::Model;

/// The jerk at the instant the cables marked in `coming` come taut: the
/// impulses applied to `state`, the cables of the taut set put taut, and
/// the kinetic energy removed returned, J: `sum_c P_c q_c.(vL - v)_c / 2`
/// (the change of `sum m |v|^2 / 2` under the impulses that solve the
/// system, exactly; for one cable `mu (q.(vL - v))^2 / 2`). Counts of cables that left the
/// set are in the phases.
pub(super) fn jerk(
    models: &[Model],
    load_masses: &[f64],
    links: &mut [Link],
    state: &mut Bodies,
    coming: &[bool; MAX_CABLES_PER_RIG],
) -> f64 {
    let mut member = [false; MAX_CABLES_PER_RIG];
    for (c, link) in links.iter().enumerate() {
        member[c] = link.law == Cable::Inextensible && (link.held() || coming[c]);
    }
    let mut set = [0usize; MAX_CABLES_PER_RIG];
    let mut impulses = [0.0; MAX_CABLES_PER_RIG];
    let mut q = [Vector3::zeros(); MAX_CABLES_PER_RIG];
    let mut closing = [0.0; MAX_CABLES_PER_RIG];
    let mut n = 0;
    // Each pass either applies the impulses or drops one cable: bounded.
    for _ in 0..=links.len() {
        n = 0;
        for (c, link) in links.iter().enumerate().filter(|(c, _)| member[*c]) {
            let r = state.loads[link.load].position - state.vehicles[link.vehicle].position;
            q[c] = r / r.norm();
            set[n] = c;
            n += 1;
        }
        let mut a = [[0.0; MAX_CABLES_PER_RIG]; MAX_CABLES_PER_RIG];
        for (row, &c) in set[..n].iter().enumerate() {
            let link = &links[c];
            let rate = state.loads[link.load].velocity - state.vehicles[link.vehicle].velocity;
            impulses[row] = q[c].dot(&rate);
            for (col, &d) in set[..n].iter().enumerate() {
                let mut weight = 0.0;
                if links[d].load == link.load {
                    weight += 1.0 / load_masses[link.load];
                }
                if links[d].vehicle == link.vehicle {
                    weight += 1.0 / models[link.vehicle].params.mass;
                }
                a[row][col] = if weight == 0.0 {
                    0.0
                } else {
                    q[c].dot(&q[d]) * weight
                };
            }
        }
        closing = impulses;
        solve(&mut a, &mut impulses, n);
        let worst = (0..n).min_by(|&i, &j| impulses[i].total_cmp(&impulses[j]));
        match worst {
            Some(row) if impulses[row] < 0.0 => {
                let c = set[row];
                member[c] = false;
                links[c].phase = Phase::Slack;
                links[c].armed = coming[c];
            }
            _ => break,
        }
    }
    let mut lost = 0.0;
    for (row, &c) in set[..n].iter().enumerate() {
        lost += 0.5 * impulses[row] * closing[row];
        let link = &mut links[c];
        let p = q[c] * impulses[row];
        state.vehicles[link.vehicle].velocity += p / models[link.vehicle].params.mass;
        state.loads[link.load].velocity -= p / load_masses[link.load];
        link.phase = Phase::Taut;
        link.armed = false;
    }
    lost
}
