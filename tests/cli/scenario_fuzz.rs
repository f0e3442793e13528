//! A property test of the scenario parser and its validation (and, in
//! `inputs.rs`, of the sweep-file, replay-CSV and mapping readers): arbitrary
//! TOML-ish text, and the built-in scenario files mutated (numbers replaced
//! with extremes, arrays lengthened and shortened, lines dropped and
//! duplicated, strings made huge), each with arbitrary override flags.
//! No input panics, and each one either yields a scenario whose run is
//! within every documented bound, or a bounded `ScenarioError` message
//! naming the file or the flag.
//!
//! It runs PROPTEST_CASES inputs per target (4096 by default, under a
//! second); QUADFRAME_FUZZ_SECONDS=600 runs each target for that long
//! instead and prints how many inputs ran (`-- --nocapture` shows it).
//!
//! Seeds: a plain `cargo test` draws every target's inputs from one fixed
//! seed ([`FIXED_SEED`]), so that CI sees the same inputs on every run and
//! a red run is a change in quadframe, not a new draw. To explore, set
//! QUADFRAME_FUZZ_SEED=random (a fresh seed per run, printed with any
//! failure) or QUADFRAME_FUZZ_SEED=N (seed N; proptest's own
//! PROPTEST_RNG_SEED=N does the same); a failure prints the input, to be
//! kept as a regression test. QUADFRAME_FUZZ_SECONDS batches use seeds
//! N, N + 1, ... from the one chosen (a fresh one each where random).

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};
use quadframe::scenario::limits::{self, Field};
use quadframe::scenario::{BUILT_IN, Overrides, Scenario, text};
use quadframe::sim::{Integrator, Simulation};

#[path = "scenario_fuzz/inputs.rs"]
mod inputs;
#[path = "scenario_fuzz/mutate.rs"]
mod mutate;

use mutate::{
    CONTROL_TOKENS, ENVIRONMENT_TOKENS, EXTREMES, Mutation, WORLD_TOKENS, apply, keys, mutation,
    tokens,
};

/// The seed of a plain run's inputs (any fixed number: the inputs it
/// draws are the ones CI has always passed).
const FIXED_SEED: u64 = 0x5eed_0021;

/// The seed of batch `batch`: QUADFRAME_FUZZ_SEED's (`random`, or a
/// number), else PROPTEST_RNG_SEED's, else [`FIXED_SEED`]; batches count
/// up from it.
fn seed(batch: u64) -> RngSeed {
    let chosen = match std::env::var("QUADFRAME_FUZZ_SEED").ok().as_deref() {
        Some("random") => RngSeed::Random,
        Some(n) => match n.parse() {
            Ok(n) => RngSeed::Fixed(n),
            Err(_) => panic!("QUADFRAME_FUZZ_SEED={n}: expected `random` or a whole number"),
        },
        None => match Config::default().rng_seed {
            RngSeed::Random => RngSeed::Fixed(FIXED_SEED),
            given => given,
        },
    };
    match chosen {
        RngSeed::Fixed(n) => RngSeed::Fixed(n.wrapping_add(batch)),
        RngSeed::Random => RngSeed::Random,
    }
}

/// Run `check` on inputs from `strategy`: PROPTEST_CASES of them, or for
/// QUADFRAME_FUZZ_SECONDS seconds. Returns how many ran.
fn fuzz<S: Strategy>(
    target: &str,
    strategy: S,
    check: impl Fn(S::Value) -> Result<(), TestCaseError>,
) -> u64 {
    let seconds: Option<u64> = std::env::var("QUADFRAME_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok());
    // Failures are reported, not saved into the checkout.
    let config = |cases, batch| Config {
        cases,
        failure_persistence: None,
        rng_seed: seed(batch),
        ..Config::default()
    };
    let mut ran = 0u64;
    match seconds {
        None => {
            // An input takes some 20 us: 4096 of them are well under a second.
            let cases = match std::env::var_os("PROPTEST_CASES") {
                Some(_) => Config::default().cases,
                None => 4096,
            };
            let mut runner = TestRunner::new(config(cases, 0));
            if let Err(e) = runner.run(&strategy, &check) {
                panic!("{target}: {e}");
            }
            ran += u64::from(cases);
        }
        Some(s) => {
            let end = Instant::now() + Duration::from_secs(s);
            let mut batch = 0;
            while Instant::now() < end {
                // A fresh runner, with the next seed, per batch.
                let mut runner = TestRunner::new(config(1000, batch));
                batch += 1;
                if let Err(e) = runner.run(&strategy, &check) {
                    panic!("{target} after {ran} inputs: {e}");
                }
                ran += 1000;
            }
        }
    }
    eprintln!(
        "{target}: {ran} inputs, no finding ({} accepted so far in this process)",
        ACCEPTED.load(Ordering::Relaxed)
    );
    ran
}

fn overrides() -> impl Strategy<Value = Overrides> {
    // Mostly no flag, so that the file's own values are seen too.
    let float = prop_oneof![
        6 => Just(None),
        1 => any::<f64>().prop_map(Some),
        2 => prop::sample::select(vec![1e-320, 1e-9, 1e-4, 0.01, 1.0, 2.0, 86_400.0, 1e308])
            .prop_map(Some),
    ];
    let fps = prop_oneof![
        Just(None),
        any::<i64>().prop_map(Some),
        (0i64..20_000).prop_map(Some)
    ];
    let integrator = prop::sample::select(vec![
        None,
        Some(Integrator::Rkmk4),
        Some(Integrator::LieEuler),
        Some(Integrator::Lgvi),
    ]);
    (float.clone(), float, fps, integrator, any::<bool>()).prop_map(
        |(duration, dt, fps, integrator, allow_long_run)| Overrides {
            duration,
            dt,
            fps,
            integrator,
            allow_long_run,
        },
    )
}

fn within(f: &Field, v: f64, what: &str) -> Result<(), TestCaseError> {
    prop_assert!(
        f.bound.contains(v),
        "{what} = {v:e} passed outside the bound of {f:?}"
    );
    Ok(())
}

/// Inputs accepted, so far, by this test process (printed with the counts:
/// a property that only ever sees errors tests little).
static ACCEPTED: AtomicU64 = AtomicU64::new(0);

/// The property: `text` with `o` gives a runnable scenario or a clear error.
fn check(text: &str, o: &Overrides) -> Result<(), TestCaseError> {
    let s = match Scenario::parse_with("fuzz.toml", text, "fuzz", o) {
        Err(e) => {
            let m = e.to_string();
            prop_assert!(
                m.starts_with("fuzz.toml") || m.starts_with("--"),
                "error names neither file nor flag: {m}"
            );
            prop_assert!(
                m.chars().count() < 4000,
                "unbounded message: {} chars",
                m.len()
            );
            return Ok(());
        }
        Ok(s) => {
            ACCEPTED.fetch_add(1, Ordering::Relaxed);
            s
        }
    };
    prop_assert!(text::name(&s.name).is_ok(), "bad name {:?}", s.name);
    prop_assert!(text::description(&s.description).is_ok());
    let spec = &s.spec();
    within(&limits::DURATION, spec.duration, "duration")?;
    within(&limits::DT, spec.dt, "dt")?;
    prop_assert!(limits::fps(i64::from(spec.fps)).is_ok());
    let p = &spec.params;
    within(&limits::MASS, p.mass, "mass")?;
    within(&limits::ARM_LENGTH, p.arm_length, "arm_length")?;
    within(&limits::GRAVITY, p.gravity, "gravity")?;
    within(&limits::THRUST_COEFFICIENT, p.thrust_coefficient, "c_T")?;
    within(&limits::MOMENT_COEFFICIENT, p.moment_coefficient, "c_M")?;
    prop_assert!(
        limits::inertia(p.inertia).is_ok(),
        "inertia {:?}",
        p.inertia
    );
    let st = &spec.initial;
    for i in 0..3 {
        within(&limits::POSITION, st.position[i], "position")?;
        within(&limits::VELOCITY, st.velocity[i], "velocity")?;
        within(&limits::ANGULAR_VELOCITY, st.body_rate[i], "body rate")?;
    }
    let r = st.rotation;
    prop_assert!((r.transpose() * r - nalgebra::Matrix3::identity()).amax() < 1e-12);
    prop_assert!(r.determinant() > 0.0);
    for rpm in spec.rotors.all_speeds() {
        within(&limits::RPM, rpm, "rpm")?;
    }
    if let Some(c) = &spec.controller {
        // The geometric law's gains; a firmware law's are the firmware's.
        for i in (0..3).filter(|_| c.law.name() == "geometric") {
            within(&limits::KX, c.law.gain("kx").unwrap()[i], "kx")?;
            within(&limits::KV, c.law.gain("kv").unwrap()[i], "kv")?;
            within(&limits::KR, c.law.gain("kr").unwrap()[i], "kr")?;
            within(&limits::KW, c.law.gain("kw").unwrap()[i], "kw")?;
        }
        within(&limits::RPM, c.limits.min_rpm, "min_rpm")?;
        within(&limits::RPM, c.limits.max_rpm, "max_rpm")?;
        prop_assert!(c.limits.min_rpm < c.limits.max_rpm);
        if let Some(tau) = c.motor.time_constant() {
            within(&limits::MOTOR_TIME_CONSTANT, tau, "motor_time_constant")?;
        }
        if let quadframe::sim::control::ControlRate::Hz(hz) = c.rate {
            prop_assert!(limits::control_rate(i64::from(hz)).is_ok());
        }
        use quadframe::sim::control::Reference;
        match &c.reference {
            Reference::Setpoint { position, .. } => {
                for i in 0..3 {
                    within(&limits::REFERENCE_POSITION, position[i], "setpoint")?;
                }
            }
            Reference::Circle { radius, period, .. } => {
                within(&limits::RADIUS, *radius, "radius")?;
                within(&limits::PERIOD, *period, "period")?;
            }
            Reference::FigureEight {
                half_length,
                half_width,
                period,
                ..
            } => {
                within(&limits::HALF_LENGTH, *half_length, "half_length")?;
                within(&limits::HALF_WIDTH, *half_width, "half_width")?;
                within(&limits::PERIOD, *period, "period")?;
            }
            Reference::Spline(spline) => {
                let n = spline.knots().len();
                prop_assert!((limits::MIN_KNOTS..=limits::MAX_KNOTS).contains(&n));
            }
        }
        // What the reference needs, the rotors give (the file's check).
        let peak = quadframe::sim::control::peak_thrust(&c.reference, p, spec.duration);
        let max = c.limits.max_rpm;
        prop_assert!(peak.thrust <= 4.0 * p.thrust_coefficient * max * max);
    }
    prop_assert!(limits::run_length(spec, o.allow_long_run).is_ok());
    world_within_bounds(&s.world, o)?;
    prop_assert!(o.allow_long_run || limits::step_count(spec) <= limits::MAX_STEPS);
    // The first interval runs, when short enough to try (it may blow up:
    // that is a failed run, exit 1, not bad input).
    if spec.steps_per_sample() <= 20_000 {
        let mut sim = Simulation::new(spec);
        prop_assert!(sim.next().is_some_and(|first| first.is_ok()));
        let _ = sim.next();
    }
    Ok(())
}

/// A world's own values: every vehicle's run within bounds, loads and
/// cables within theirs, references valid.
fn world_within_bounds(w: &quadframe::sim::WorldSpec, o: &Overrides) -> Result<(), TestCaseError> {
    use quadframe::sim::cable::Cable;
    use quadframe::sim::world::{MAX_CABLES, MAX_LOADS, MAX_VEHICLES};
    prop_assert!((1..=MAX_VEHICLES).contains(&w.vehicles.len()));
    prop_assert!(w.loads.len() <= MAX_LOADS && w.cables.len() <= MAX_CABLES);
    for (i, v) in w.vehicles.iter().enumerate() {
        prop_assert!(text::body_name(&v.name).is_ok() || w.vehicles.len() == 1);
        let r = &w.run(i);
        prop_assert!(limits::run_length(r, o.allow_long_run).is_ok());
        environment_within_bounds(r)?;
    }
    for l in &w.loads {
        prop_assert!(text::body_name(&l.name).is_ok());
        within(&limits::LOAD_MASS, l.mass, "load mass")?;
        within(&limits::LOAD_RADIUS, l.radius, "load radius")?;
        for i in 0..3 {
            within(&limits::LOAD_POSITION, l.position[i], "load position")?;
            within(&limits::LOAD_VELOCITY, l.velocity[i], "load velocity")?;
        }
        prop_assert!(w.cables.iter().any(|c| std::ptr::eq(&w.loads[c.load], l)));
    }
    for c in &w.cables {
        prop_assert!(c.vehicle < w.vehicles.len() && c.load < w.loads.len());
        within(&limits::CABLE_LENGTH, c.length, "cable length")?;
        let d = (w.loads[c.load].position - w.vehicles[c.vehicle].initial.position).norm();
        prop_assert!(d >= limits::MIN_LOAD_DISTANCE * c.length);
        match c.law {
            Cable::Inextensible => prop_assert!(d <= c.length * (1.0 + 1e-6)),
            Cable::Elastic { stiffness, damping } => {
                within(&limits::STIFFNESS, stiffness, "stiffness")?;
                within(&limits::DAMPING, damping, "damping")?;
            }
        }
    }
    Ok(())
}

/// A vehicle's environment: every value within its bound, ground effect
/// only over a ground.
fn environment_within_bounds(r: &quadframe::sim::run::RunSpec) -> Result<(), TestCaseError> {
    use quadframe::sim::environment::wind::MeanWind;
    let e = &r.environment;
    prop_assert!(e.ground_effect.is_none() || e.ground.is_some());
    if let Some(g) = &e.ground {
        within(&limits::GROUND_HEIGHT, g.height, "ground height")?;
        within(&limits::CONTACT_STIFFNESS, g.contact.stiffness, "stiffness")?;
        within(&limits::CONTACT_DAMPING, g.contact.damping, "damping")?;
        within(&limits::CONTACT_FRICTION, g.contact.friction, "friction")?;
        within(&limits::CONTACT_SLIP_SPEED, g.contact.slip_speed, "slip")?;
        let rate = limits::mode_rate(r.params.mass / 4.0, g.contact.stiffness, g.contact.damping);
        prop_assert!(rate * r.step() <= limits::MAX_CONTACT_MODE_STEP);
    }
    if let Some(d) = &e.drag {
        within(&limits::ROTOR_DRAG, d.rotor_inplane, "kd")?;
        within(&limits::ROTOR_AXIAL_DRAG, d.rotor_axial, "kz")?;
        for i in 0..3 {
            within(&limits::BODY_LINEAR_DRAG, d.body_linear[i], "linear drag")?;
            within(
                &limits::BODY_QUADRATIC_DRAG,
                d.body_quadratic[i],
                "quadratic drag",
            )?;
        }
    }
    if let Some(wind) = &e.wind {
        let points = match &wind.mean {
            MeanWind::Constant(v) => vec![*v],
            MeanWind::Schedule(p) => p.iter().map(|p| p.velocity).collect(),
        };
        prop_assert!(points.len() <= limits::MAX_WIND_POINTS);
        for v in points {
            for i in 0..3 {
                within(&limits::WIND, v[i], "wind")?;
            }
        }
        if let Some(t) = &wind.turbulence {
            within(&limits::AIRSPEED, t.airspeed, "airspeed")?;
            for i in 0..3 {
                within(
                    &limits::SCALE_LENGTH,
                    t.params.scale_lengths[i],
                    "scale length",
                )?;
                within(&limits::INTENSITY, t.params.intensities[i], "intensity")?;
            }
        }
    }
    if let Some(h) = &e.health {
        for t in [0.0, r.duration] {
            for eff in h.efficiency_at(t) {
                within(&limits::EFFICIENCY, eff, "efficiency")?;
            }
        }
    }
    Ok(())
}

#[test]
fn arbitrary_text_never_panics_and_is_runnable_or_refused() {
    let pieces =
        prop::collection::vec(prop::sample::select(tokens()), 0..80).prop_map(|t| t.concat());
    let chars = prop::collection::vec(any::<char>(), 0..200).prop_map(String::from_iter);
    // Lines of `key = value` under random headers: well-formed TOML that
    // reaches the checks of each field.
    let headers = prop::sample::select(vec![
        "",
        "[vehicle]\n",
        "[initial]\n",
        "[rotors]\n",
        "[[rotors.schedule]]\n",
        "[controller]\n",
        "[reference]\n",
        "[[reference.waypoint]]\n",
        "[[vehicle]]\nname = \"a\"\n",
        "[vehicle.initial]\n",
        "[vehicle.controller]\n",
        "[[load]]\nname = \"p\"\n",
        "[[cable]]\nvehicle = \"a\"\nload = \"p\"\n",
        "[[cable]]\n",
        "[ground]\n",
        "[ground]\nheight = 0.5\n[ground_effect]\n",
        "[drag]\n",
        "[wind]\n",
        "[[wind.point]]\n",
        "[wind]\nvelocity = [1, 0, 0]\n[wind.turbulence]\n",
        "[[rotor_failure]]\n",
        "[[rotor_failure]]\nt = 0.1\n",
    ]);
    let keys = prop::sample::select(keys());
    let values = prop_oneof![
        prop::sample::select(EXTREMES),
        prop::sample::select(tokens()),
        prop::sample::select(CONTROL_TOKENS),
        prop::sample::select(WORLD_TOKENS),
        prop::sample::select(ENVIRONMENT_TOKENS)
    ];
    let line = (headers, keys, values).prop_map(|(h, k, v)| format!("{h}{k} = {v}\n"));
    let lines = (any::<bool>(), prop::collection::vec(line, 0..12)).prop_map(|(d, l)| {
        let start = if d { "duration = 0.5\n" } else { "" };
        format!("{start}{}", l.concat())
    });
    let text = prop_oneof![3 => pieces, 1 => chars, 4 => lines];
    fuzz("arbitrary text", (text, overrides()), |(t, o)| {
        check(&t, &o)
    });
}

#[test]
fn mutated_built_in_scenarios_are_runnable_or_refused() {
    let files: Vec<&str> = BUILT_IN.iter().map(|(_, t)| *t).collect();
    let strategy = (
        prop::sample::select(files),
        prop::collection::vec(mutation(), 1..4),
        overrides(),
    );
    fuzz("mutated built-ins", strategy, |(file, ms, o)| {
        let text = ms.iter().fold(file.to_string(), |t, m| apply(&t, m));
        check(&text, &o)
    });
}

#[test]
fn the_mutations_do_change_the_files() {
    // The property above is only as good as its edits: each kind must bite.
    let spin = BUILT_IN.iter().find(|(n, _)| *n == "spin").unwrap().1;
    let original = Scenario::parse("spin.toml", spin, "spin").ok();
    assert!(original.is_some());
    for m in [
        Mutation::Number(3, "1e308"),
        Mutation::DropLine(6),
        Mutation::DuplicateLine(6),
        Mutation::Lengthen(0),
        Mutation::Shorten(0),
        Mutation::HugeString(0, 10),
        Mutation::Insert(0, "x = 1".into()),
    ] {
        let edited = apply(spin, &m);
        assert_ne!(edited, spin, "{m:?} changed nothing");
        let parsed = Scenario::parse("spin.toml", &edited, "spin").ok();
        assert_ne!(parsed, original, "{m:?} left the scenario the same");
    }
}

#[test]
fn a_plain_run_draws_the_same_inputs_every_time() {
    // CI must not go red on a new draw: without QUADFRAME_FUZZ_SEED, two
    // runners draw the same inputs.
    if std::env::var_os("QUADFRAME_FUZZ_SEED").is_some() {
        eprintln!("SKIPPED: QUADFRAME_FUZZ_SEED is set: seeds chosen by hand");
        return;
    }
    use proptest::strategy::ValueTree;
    let draw = || {
        let config = Config {
            rng_seed: seed(0),
            ..Config::default()
        };
        let mut runner = TestRunner::new(config);
        (0..8)
            .map(|_| any::<u64>().new_tree(&mut runner).unwrap().current())
            .collect::<Vec<u64>>()
    };
    assert_eq!(draw(), draw());
}
