//! Closed-loop flight through `Simulation`: the geometric law against the
//! motions it must produce exactly, the zero-order hold, the motor lag and
//! the saturation figures; and the open-loop runs left bit for bit as they
//! were.

use quadframe::sim::run::RunSpec;
use quadframe::sim::{Integrator, Sample};

use super::{built_in, samples};

/// FNV-1a over the bits of everything a sample carries that the open-loop
/// run computes: time, state, rotor speeds, command.
fn digest(run: &[Sample]) -> u64 {
    let mut hash = 0xcbf2_9ce4_8422_2325_u64;
    let mut eat = |v: f64| {
        for byte in v.to_bits().to_le_bytes() {
            hash = (hash ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for s in run {
        eat(s.t);
        s.state.position.iter().for_each(|&v| eat(v));
        s.state.velocity.iter().for_each(|&v| eat(v));
        s.state.rotation.iter().for_each(|&v| eat(v));
        s.state.body_rate.iter().for_each(|&v| eat(v));
        s.rotor_rpm.iter().for_each(|&v| eat(v));
        eat(s.command.thrust_total);
        s.command.torque.iter().for_each(|&v| eat(v));
    }
    hash
}

#[test]
fn open_loop_runs_are_bit_for_bit_the_recorded_ones() {
    // Digests recorded before the integrators took a forcing source and the
    // run a controller: any change to the open-loop arithmetic shows here.
    let mut found = Vec::new();
    for name in ["yaw", "ascend", "hover", "tumble", "spin", "flip"] {
        for integrator in Integrator::ALL {
            let spec = RunSpec {
                integrator,
                duration: 1.0,
                ..built_in(name).spec
            };
            found.push(format!(
                "{name}/{integrator}: {:016x}",
                digest(&samples(&spec))
            ));
        }
    }
    let found = found.join("\n");
    assert_eq!(found, RECORDED.trim());
}

const RECORDED: &str = "
yaw/rkmk4: f15f43d3c8beec91
yaw/lie-euler: f272cfb71c77d0fd
yaw/lgvi: 30dc96266f071778
ascend/rkmk4: 70356eeaf815398b
ascend/lie-euler: 6306d987009c37b1
ascend/lgvi: db91a10e217d0a17
hover/rkmk4: f354f934cd19eb26
hover/lie-euler: f354f934cd19eb26
hover/lgvi: f354f934cd19eb26
tumble/rkmk4: 35ba99ade9fbeb35
tumble/lie-euler: 2e5c11b79b67f7f7
tumble/lgvi: a0961e16be9b7ec5
spin/rkmk4: 12950f71b6ccadb7
spin/lie-euler: 10adab9db954f067
spin/lgvi: 59af8f22a4988033
flip/rkmk4: 773162f01738aa37
flip/lie-euler: 082e11f2dc12abaf
flip/lgvi: 500ab4515a6857ac
";
