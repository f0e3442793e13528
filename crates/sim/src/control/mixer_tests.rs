//! Unit tests of the mixer: the exact inverse of the forward map where no
//! rotor saturates, the order in which a command is given up, the limits.

use nalgebra::Vector3;

use super::*;

/// Relative roundoff allowed against the size of the terms summed: each
/// component of `(f, M)` is a sum of four terms of size `T_i`, `a T_i` or
/// `(c_M/c_T) T_i`, so its error is relative to those, not to the
/// (possibly cancelling) sum. The 4x4 solve and the square root add a few
/// ulp times the allocation's condition number (~4); 1e-12 is ~4,500 ulp,
/// far above the ~10 ulp measured and far below any real error.
const TOL: f64 = 1e-12;

fn vehicle() -> (VehicleParams, RotorLayout) {
    let p = VehicleParams::default();
    (p, RotorLayout::of(&p))
}

fn default_mixer() -> Mixer {
    let (p, l) = vehicle();
    Mixer::new(&p, &l, RotorLimits::default()).unwrap()
}

fn wrench(f: f64, m1: f64, m2: f64, m3: f64) -> Wrench {
    Wrench {
        thrust_total: f,
        torque: Vector3::new(m1, m2, m3),
    }
}

/// Deterministic numbers in [0, 1): xorshift64*.
struct Numbers(u64);

impl Numbers {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn signed(&mut self) -> f64 {
        2.0 * self.next() - 1.0
    }
}

/// Largest error of `got` against `want`, each component over its term size.
fn wrench_error(p: &VehicleParams, want: &Wrench, got: &Wrench) -> f64 {
    let f = want.thrust_total.abs().max(got.thrust_total.abs());
    let arm = p.arm_length / std::f64::consts::SQRT_2;
    let yaw = p.moment_coefficient / p.thrust_coefficient;
    let d = got.torque - want.torque;
    [
        (got.thrust_total - want.thrust_total).abs() / f,
        d.x.abs() / (arm * f),
        d.y.abs() / (arm * f),
        d.z.abs() / (yaw * f),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

#[test]
fn forward_map_then_mix_is_the_identity_on_unsaturated_commands() {
    let (p, l) = vehicle();
    let mixer = default_mixer();
    let mg = p.mass * p.gravity;
    let arm = p.arm_length / std::f64::consts::SQRT_2;
    let k = p.moment_coefficient / p.thrust_coefficient;
    let mut n = Numbers(0x9e37_79b9_7f4a_7c15);
    let (mut worst_wrench, mut worst_rpm) = (0.0_f64, 0.0_f64);
    for _ in 0..20_000 {
        // Commands around hover, small enough that no rotor saturates.
        let f = mg * (1.0 + 0.5 * n.signed());
        let command = wrench(
            f,
            0.1 * arm * f * n.signed(),
            0.1 * arm * f * n.signed(),
            0.1 * k * f * n.signed(),
        );
        let mixed = mixer.mix(&command);
        assert_eq!(mixed.saturated, [false; 4], "{command:?}");
        let back = Wrench::from_rotors(&p, &l, &mixed.rpm);
        let err = wrench_error(&p, &command, &back);
        assert!(err <= TOL, "{command:?}: {err:e}");
        worst_wrench = worst_wrench.max(err);

        // And speeds -> wrench -> speeds.
        let rpm = [0; 4].map(|_| 3_000.0 + 18_000.0 * n.next());
        let again = mixer.mix(&Wrench::from_rotors(&p, &l, &rpm));
        assert_eq!(again.saturated, [false; 4], "{rpm:?}");
        for i in 0..4 {
            let err = (again.rpm[i] - rpm[i]).abs() / rpm[i];
            assert!(err <= TOL, "{rpm:?} rotor {i}: {err:e}");
            worst_rpm = worst_rpm.max(err);
        }
    }
    eprintln!("mixer identity: worst wrench error {worst_wrench:e}, worst rpm error {worst_rpm:e}");
}

#[test]
fn the_scale_for_huge_commands_is_two_to_the_minus_256() {
    assert_eq!(TAME, 2f64.powi(-256));
}

#[test]
fn hover_mixes_to_the_hover_speed_on_every_rotor() {
    let (p, _) = vehicle();
    let mixed = default_mixer().mix(&wrench(p.mass * p.gravity, 0.0, 0.0, 0.0));
    for r in mixed.rpm {
        assert!((r - p.hover_rpm()).abs() <= 4.0 * f64::EPSILON * r, "{r}");
    }
}

#[test]
fn yaw_is_given_up_first_keeping_thrust_and_roll_pitch() {
    let (p, l) = vehicle();
    let mixer = default_mixer();
    let mg = p.mass * p.gravity;
    let arm = p.arm_length / std::f64::consts::SQRT_2;
    let k = p.moment_coefficient / p.thrust_coefficient;
    for (m1, m2) in [(0.0, 0.0), (0.1, -0.05), (-0.2, 0.15)] {
        for yaw in [5.0, -5.0, 1e3] {
            let command = wrench(mg, m1 * arm * mg, m2 * arm * mg, yaw * k * mg);
            let mixed = mixer.mix(&command);
            let got = Wrench::from_rotors(&p, &l, &mixed.rpm);
            let kept = wrench(mg, command.torque.x, command.torque.y, got.torque.z);
            assert!(
                wrench_error(&p, &kept, &got) <= TOL,
                "{command:?} -> {got:?}"
            );
            // Yaw is reduced, not reversed, and as large as the limits allow:
            // some rotor is pinned at a limit.
            assert!(got.torque.z * yaw > 0.0 && got.torque.z.abs() < command.torque.z.abs());
            assert!(mixed.saturated.iter().any(|&s| s), "{mixed:?}");
            for (r, s) in mixed.rpm.iter().zip(mixed.saturated) {
                assert!(!s || *r == 0.0 || *r == 21_702.0, "{mixed:?}");
            }
        }
    }
    // Pure yaw at hover thrust: the rotors slowed reach 0 rpm first, at
    // |M3| = 4 k (f/4) = k f.
    let mixed = mixer.mix(&wrench(mg, 0.0, 0.0, 100.0 * k * mg));
    let got = Wrench::from_rotors(&p, &l, &mixed.rpm);
    assert!((got.torque.z - k * mg).abs() <= TOL * k * mg, "{got:?}");
    assert_eq!(mixed.saturated, [true, false, true, false], "{mixed:?}");
}

#[test]
fn roll_pitch_is_scaled_together_where_dropping_yaw_is_not_enough() {
    let (p, l) = vehicle();
    let mixer = default_mixer();
    let mg = p.mass * p.gravity;
    let arm = p.arm_length / std::f64::consts::SQRT_2;
    let k = p.moment_coefficient / p.thrust_coefficient;
    for (m1, m2, m3) in [
        (3.0, 1.0, 0.5),
        (-2.0, 2.5, -0.3),
        (0.0, -4.0, 0.0),
        (5.0, 0.0, 2.0),
    ] {
        let command = wrench(mg, m1 * arm * mg, m2 * arm * mg, m3 * k * mg);
        let mixed = mixer.mix(&command);
        let got = Wrench::from_rotors(&p, &l, &mixed.rpm);
        // Thrust kept exactly; roll/pitch a positive multiple of the command.
        assert!((got.thrust_total - mg).abs() <= TOL * mg, "{got:?}");
        let (want, have) = (command.torque.xy(), got.torque.xy());
        let scale = have.dot(&want) / want.norm_squared();
        assert!(scale > 0.0 && scale < 1.0, "{scale}");
        assert!(
            (have - scale * want).norm() <= TOL * arm * mg,
            "{have:?} vs {want:?}"
        );
        // Yaw only in the commanded sense, never more than asked.
        assert!(got.torque.z * m3 >= 0.0 || got.torque.z.abs() <= TOL * k * mg);
        assert!(got.torque.z.abs() <= command.torque.z.abs() + TOL * k * mg);
        assert!(mixed.saturated.iter().any(|&s| s), "{mixed:?}");
    }
}

#[test]
fn thrust_beyond_what_the_rotors_give_is_held_at_their_limit() {
    let mixer = default_mixer();
    let full = mixer.mix(&wrench(1.0, 1e-3, -1e-3, 1e-4));
    assert_eq!(full.rpm, [21_702.0; 4]);
    assert_eq!(full.saturated, [true; 4]);
    let none = mixer.mix(&wrench(-0.1, 1e-3, 0.0, 0.0));
    assert_eq!(none.rpm, [0.0; 4]);
    assert_eq!(none.saturated, [true; 4]);
    // Zero command: met exactly, nothing saturated although at 0 rpm.
    let zero = mixer.mix(&wrench(0.0, 0.0, 0.0, 0.0));
    assert_eq!(zero.rpm, [0.0; 4]);
    assert_eq!(zero.saturated, [false; 4]);
}

#[test]
fn no_command_ever_drives_a_rotor_past_a_limit() {
    let (p, l) = vehicle();
    let values = [
        0.0,
        1e-300,
        -1e-300,
        1e-6,
        -1e-6,
        1e-3,
        -1e-3,
        0.1,
        -0.1,
        0.265,
        0.6,
        1e3,
        -1e3,
        1e300,
        -1e300,
        f64::MAX,
        f64::MIN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    for limits in [
        RotorLimits::default(),
        RotorLimits {
            min_rpm: 4_070.0,
            max_rpm: 21_666.0,
        },
    ] {
        let mixer = Mixer::new(&p, &l, limits).unwrap();
        for &f in &values {
            for &m1 in &values {
                for &m2 in &values {
                    for &m3 in &values {
                        let command = wrench(f, m1, m2, m3);
                        let mixed = mixer.mix(&command);
                        for r in mixed.rpm {
                            assert!(
                                r >= limits.min_rpm && r <= limits.max_rpm,
                                "{command:?} -> {mixed:?}"
                            );
                        }
                        if mixed.saturated == [false; 4] {
                            // Not saturated: the command was met.
                            let got = Wrench::from_rotors(&p, &l, &mixed.rpm);
                            assert!(wrench_error(&p, &command, &got) <= TOL, "{command:?}");
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn a_positive_minimum_speed_is_a_limit_like_the_maximum() {
    let (p, l) = vehicle();
    let limits = RotorLimits {
        min_rpm: 4_070.0,
        max_rpm: 21_666.0,
    };
    let mixer = Mixer::new(&p, &l, limits).unwrap();
    let mg = p.mass * p.gravity;
    let k = p.moment_coefficient / p.thrust_coefficient;
    let mixed = mixer.mix(&wrench(mg, 0.0, 0.0, -100.0 * k * mg));
    let got = Wrench::from_rotors(&p, &l, &mixed.rpm);
    assert!((got.thrust_total - mg).abs() <= TOL * mg);
    assert!(got.torque.xy().norm() <= TOL * mg * p.arm_length);
    // Rotors 2 and 4 (s = +1) slow down to the minimum.
    assert_eq!(mixed.saturated, [false, true, false, true], "{mixed:?}");
    assert_eq!([mixed.rpm[1], mixed.rpm[3]], [4_070.0; 2]);
}

#[test]
fn a_mixer_for_impossible_limits_or_a_degenerate_vehicle_is_refused() {
    let (p, l) = vehicle();
    for (min_rpm, max_rpm) in [
        (-1.0, 100.0),
        (100.0, 100.0),
        (200.0, 100.0),
        (f64::NAN, 1.0),
        (0.0, f64::INFINITY),
    ] {
        let err = Mixer::new(&p, &l, RotorLimits { min_rpm, max_rpm }).unwrap_err();
        assert!(matches!(err, MixerError::Limits { .. }), "{err}");
    }
    let no_yaw = VehicleParams {
        moment_coefficient: 0.0,
        ..p
    };
    assert!(matches!(
        Mixer::new(&no_yaw, &l, RotorLimits::default()),
        Err(MixerError::Coefficients { .. })
    ));
    let stacked = RotorLayout {
        positions: [Vector3::new(0.01, 0.0, 0.0); 4],
        ..l
    };
    assert_eq!(
        Mixer::new(&p, &stacked, RotorLimits::default()),
        Err(MixerError::Singular)
    );
    // Centre of mass outside the footprint: rotors all ahead of it.
    let shifted = RotorLayout {
        positions: l.positions.map(|r| r + Vector3::new(0.1, 0.0, 0.0)),
        ..l
    };
    assert_eq!(
        Mixer::new(&p, &shifted, RotorLimits::default()),
        Err(MixerError::Unbalanced)
    );
}

#[test]
fn a_roll_pitch_that_fits_only_with_its_yaw_is_met_in_full() {
    // Symptom: unequal speeds mixed back 1.6% off, unflagged; cause: roll/pitch
    // was tested for fit before yaw was added, though the yaw made the room.
    let (p, l) = vehicle();
    let rpm = [
        5_729.349_205_896_689,
        19_594.301_610_946_77,
        4_353.598_052_200_287,
        8_954.722_979_154_314,
    ];
    let mixed = default_mixer().mix(&Wrench::from_rotors(&p, &l, &rpm));
    assert_eq!(mixed.saturated, [false; 4]);
    for (got, want) in mixed.rpm.iter().zip(rpm) {
        assert!((got - want).abs() <= TOL * want, "{mixed:?}");
    }
}

#[test]
fn pure_roll_beyond_the_limits_is_cut_to_what_the_rotors_give() {
    // Hover thrust, no yaw: the rotors slowed reach 0 rpm first (f/4 is
    // below the room to the top), at |M1| = 4 a (f/4) = a f.
    let (p, l) = vehicle();
    let mg = p.mass * p.gravity;
    let arm = p.arm_length / std::f64::consts::SQRT_2;
    for sign in [1.0, -1.0] {
        let mixed = default_mixer().mix(&wrench(mg, sign * 10.0 * arm * mg, 0.0, 0.0));
        let got = Wrench::from_rotors(&p, &l, &mixed.rpm);
        let want = wrench(mg, sign * arm * mg, 0.0, 0.0);
        assert!(wrench_error(&p, &want, &got) <= TOL, "{got:?}");
        assert_eq!(
            mixed.saturated.iter().filter(|&&s| s).count(),
            2,
            "{mixed:?}"
        );
    }
}

#[test]
fn yaw_alone_is_given_up_wherever_that_suffices_over_random_commands() {
    // Where the command without yaw fits, thrust and roll/pitch must come
    // out whole; elsewhere thrust stays whole and roll/pitch keep their
    // direction. Yaw never reverses or grows.
    let (p, l) = vehicle();
    let mixer = default_mixer();
    let mg = p.mass * p.gravity;
    let arm = p.arm_length / std::f64::consts::SQRT_2;
    let k = p.moment_coefficient / p.thrust_coefficient;
    let mut n = Numbers(0x2545_f491_4f6c_dd1d);
    let (mut yaw_only, mut roll_pitch_cut) = (0, 0);
    for _ in 0..20_000 {
        let f = mg * (1.0 + 0.7 * n.signed());
        let (m1, m2, m3) = (
            0.6 * arm * f * n.signed(),
            0.6 * arm * f * n.signed(),
            4.0 * k * f * n.signed(),
        );
        let command = wrench(f, m1, m2, m3);
        let mixed = mixer.mix(&command);
        let got = Wrench::from_rotors(&p, &l, &mixed.rpm);
        assert!(
            (got.thrust_total - f).abs() <= TOL * f,
            "{command:?} -> {got:?}"
        );
        assert!(got.torque.z * m3 >= -TOL * k * f, "{command:?} -> {got:?}");
        assert!(
            got.torque.z.abs() <= m3.abs() + TOL * k * f,
            "{command:?} -> {got:?}"
        );
        if mixer.mix(&wrench(f, m1, m2, 0.0)).saturated == [false; 4] {
            let kept = wrench(f, m1, m2, got.torque.z);
            assert!(
                wrench_error(&p, &kept, &got) <= TOL,
                "{command:?} -> {got:?}"
            );
            yaw_only += 1;
        } else {
            let (want, have) = (command.torque.xy(), got.torque.xy());
            let scale = have.dot(&want) / want.norm_squared();
            // Up to 1: a yaw share may make the room roll/pitch lacked alone.
            assert!(scale > 0.0 && scale <= 1.0 + TOL, "{command:?}: {scale}");
            assert!((have - scale * want).norm() <= TOL * arm * f, "{command:?}");
            roll_pitch_cut += 1;
        }
    }
    // Both branches are exercised.
    assert!(
        yaw_only > 1_000 && roll_pitch_cut > 1_000,
        "{yaw_only} {roll_pitch_cut}"
    );
}
