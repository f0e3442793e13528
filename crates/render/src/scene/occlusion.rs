//! What hides a label's anchor: the bodies drawn between it and the eye.
//! A drone is taken as the flat disc its rotors span (in its b1-b2
//! plane), a load as its sphere, both as drawn (times the drone's
//! factor). A label whose arrow tip lies behind one of them is not
//! written (`Builder::label`), as one under the floor is not.

use nalgebra::Vector3;

use super::world::MAX_LOADS;
use super::{MAX_POSES, SceneContent, Stage};

/// How far out the rotor discs reach, in arms (the rotor tips).
const DISC_ARMS: f64 = 1.55;

/// A body that may hide what lies behind it, NED, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Occluder {
    /// A drone: the disc round `centre`, normal `normal` (b3), of `radius`.
    Disc {
        centre: Vector3<f64>,
        normal: Vector3<f64>,
        radius: f64,
    },
    /// A load: the sphere round `centre` of `radius`.
    Sphere { centre: Vector3<f64>, radius: f64 },
}

impl Occluder {
    fn centre(&self) -> Vector3<f64> {
        match *self {
            Occluder::Disc { centre, .. } | Occluder::Sphere { centre, .. } => centre,
        }
    }

    /// True where `p` lies behind this body seen along `eye` (the unit
    /// vector towards the camera, an orthographic view).
    pub(super) fn hides(&self, p: Vector3<f64>, eye: Vector3<f64>) -> bool {
        match *self {
            Occluder::Disc {
                centre,
                normal,
                radius,
            } => {
                // Where the ray from p towards the eye meets the disc's plane.
                let facing = eye.dot(&normal);
                if facing.abs() < 1e-6 {
                    return false;
                }
                let t = (centre - p).dot(&normal) / facing;
                t > 0.0 && (p + eye * t - centre).norm() < radius
            }
            Occluder::Sphere { centre, radius } => {
                let q = p - centre;
                let along = q.dot(&eye);
                let across = (q.norm_squared() - along * along).max(0.0);
                across < radius * radius && along < (radius * radius - across).sqrt()
            }
        }
    }
}

/// The bodies of `content` as `stage` draws them: each pose's rotor disc
/// (resting on the ground where it rests there) and each load's sphere,
/// at least `least_load` m in radius (the least a load is drawn with).
pub(super) fn occluders(stage: &Stage, content: &SceneContent, least_load: f64) -> Vec<Occluder> {
    let arm = stage.rotors.positions[0].norm() * stage.drone_scale;
    let discs = content.poses.iter().take(MAX_POSES).map(|pose| {
        let pose = stage.drawn_pose(pose);
        Occluder::Disc {
            centre: pose.position,
            normal: pose.rotation.column(2).into_owned(),
            radius: DISC_ARMS * arm,
        }
    });
    let spheres = content
        .loads
        .iter()
        .take(MAX_LOADS)
        .map(|l| Occluder::Sphere {
            centre: l.position,
            radius: (l.radius * stage.drone_scale).max(least_load),
        });
    discs
        .chain(spheres)
        .filter(|o| o.centre().iter().all(|v| v.is_finite()))
        .collect()
}

/// True where one of `bodies` other than the one centred on `own` hides
/// `p` seen along `eye`.
pub(super) fn hidden(
    bodies: &[Occluder],
    p: Vector3<f64>,
    own: Vector3<f64>,
    eye: Vector3<f64>,
) -> bool {
    bodies
        .iter()
        .filter(|o| (o.centre() - own).norm() > 1e-9)
        .any(|o| o.hides(p, eye))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sphere_hides_what_is_behind_it_and_not_what_is_before_or_beside_it() {
        let ball = Occluder::Sphere {
            centre: Vector3::zeros(),
            radius: 1.0,
        };
        let eye = Vector3::z();
        assert!(ball.hides(Vector3::new(0.0, 0.0, -3.0), eye));
        assert!(ball.hides(Vector3::new(0.5, 0.5, 0.0), eye));
        assert!(!ball.hides(Vector3::new(0.0, 0.0, 1.5), eye));
        assert!(!ball.hides(Vector3::new(1.1, 0.0, -3.0), eye));
        // On the limb: just behind the surface, a point 0.6 off the axis
        // is hidden below z = 0.8 only.
        assert!(ball.hides(Vector3::new(0.6, 0.0, 0.79), eye));
        assert!(!ball.hides(Vector3::new(0.6, 0.0, 0.81), eye));
    }

    #[test]
    fn a_disc_hides_what_is_behind_it_face_on_and_nothing_edge_on() {
        let disc = Occluder::Disc {
            centre: Vector3::zeros(),
            normal: Vector3::z(),
            radius: 1.0,
        };
        let eye = Vector3::new(0.0, 0.6, 0.8);
        // Behind the plane, at z = -2, the ray towards the eye meets it
        // at t = 2.5, 1.5 along y: from (0, -1.3) inside, from (0, 0) not.
        assert!(disc.hides(Vector3::new(0.0, -1.3, -2.0), eye));
        assert!(!disc.hides(Vector3::new(0.0, 0.0, -2.0), eye));
        assert!(!disc.hides(Vector3::new(0.0, -1.5, 2.0), eye));
        assert!(!disc.hides(Vector3::new(0.0, 0.0, -1.0), Vector3::x()));
        // Its own body hides nothing of its own.
        let bodies = [disc];
        let p = Vector3::new(0.0, -1.3, -2.0);
        assert!(hidden(&bodies, p, Vector3::x(), eye));
        assert!(!hidden(&bodies, p, Vector3::zeros(), eye));
    }
}
