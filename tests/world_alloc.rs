//! The world step does not allocate: `WorldSimulation::advance_into`
//! reuses the sample's buffers, so after the first sample a run of
//! independent drones, a load that jerks taut and swings, an elastic
//! cable and two controlled drones carrying one load take no allocation.
//! A counting global allocator (this test binary's own) proves it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::Vector3;
use quadframe::sim::cable::Cable;
use quadframe::sim::control::{ClosedLoop, Reference};
use quadframe::sim::run::RunSpec;
use quadframe::sim::world::{CableSpec, LoadSpec, WorldSample, WorldSpec};
use quadframe::sim::{Integrator, RotorCommand, State, VehicleParams, WorldSimulation};

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const MQ: f64 = 0.027;
const ML: f64 = 0.010;
const G: f64 = 9.81;

fn run(initial: State, rotors: [f64; 4], controller: Option<ClosedLoop>) -> RunSpec {
    RunSpec {
        params: VehicleParams::default(),
        initial,
        rotors: RotorCommand::Constant(rotors),
        controller,
        integrator: Integrator::Rkmk4,
        duration: 1.0,
        dt: 1e-3,
        fps: 50,
        environment: Default::default(),
    }
}

fn at(x: f64, y: f64, z: f64) -> State {
    State {
        position: Vector3::new(x, y, z),
        ..State::at_rest()
    }
}

fn hover(thrust: f64) -> [f64; 4] {
    [(thrust / (4.0 * VehicleParams::default().thrust_coefficient)).sqrt(); 4]
}

fn world() -> WorldSpec {
    let hold = |x: f64| {
        let params = VehicleParams::default();
        let reference = Reference::Setpoint {
            position: Vector3::new(x, 0.0, -1.0),
            yaw: 0.0,
        };
        Some(ClosedLoop::with_defaults(&params, reference))
    };
    let mut tumble = at(0.0, 5.0, 0.0);
    tumble.body_rate = Vector3::new(3.0, -2.0, 5.0);
    let vehicles = [
        (
            "free",
            run(tumble, [15_000.0, 14_000.0, 15_500.0, 14_200.0], None),
        ),
        ("dropper", run(at(2.0, 0.0, 0.0), hover(MQ * G), None)),
        (
            "bouncer",
            run(at(4.0, 0.0, 0.0), hover((MQ + ML) * G), None),
        ),
        ("left", run(at(-0.3, 0.0, -1.0), [0.0; 4], hold(-0.3))),
        ("right", run(at(0.3, 0.0, -1.0), [0.0; 4], hold(0.3))),
    ];
    let load = |name: &str, x: f64, z: f64| LoadSpec {
        name: name.to_string(),
        mass: ML,
        radius: 0.02,
        position: Vector3::new(x, 0.0, z),
        velocity: Vector3::zeros(),
    };
    let cable = |vehicle, load, length, law| CableSpec {
        name: format!("{vehicle}-{load}"),
        vehicle,
        load,
        length,
        law,
    };
    WorldSpec::of_runs(
        &vehicles,
        vec![
            load("dropped", 2.3, 0.0),
            load("bounced", 4.0, 0.52),
            load("shared", 0.0, -0.6),
        ],
        vec![
            cable(1, 0, 0.5, Cable::Inextensible),
            cable(
                2,
                1,
                0.5,
                Cable::Elastic {
                    stiffness: 20.0,
                    damping: 0.01,
                },
            ),
            cable(3, 2, 0.5, Cable::Inextensible),
            cable(4, 2, 0.5, Cable::Inextensible),
        ],
    )
}

#[test]
fn world_step_allocates_nothing_after_the_first_sample() {
    let mut sim = WorldSimulation::new(&world());
    let mut out = WorldSample::empty();
    sim.advance_into(&mut out).unwrap().unwrap();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut count = 1;
    while let Some(result) = sim.advance_into(&mut out) {
        result.unwrap();
        count += 1;
    }
    let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
    let stats = sim.world_stats();
    println!("{count} samples, {allocations} allocations, {stats:?}");
    assert_eq!(count, 51);
    // The run did what it is here to show: a jerk, the elastic cable's
    // kinks, a rig of two controlled drones.
    assert!(stats.jerks >= 1 && stats.elastic_switches >= 1, "{stats:?}");
    assert_eq!(allocations, 0);
    // The check can fail: the iterator allocates its sample each time.
    let mut sim = WorldSimulation::new(&world());
    sim.next().unwrap().unwrap();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    sim.next().unwrap().unwrap();
    assert!(ALLOCATIONS.load(Ordering::Relaxed) > before);
}
