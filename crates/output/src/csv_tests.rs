//! Tests of the CSV writer: a single drone's file, and a world's long form.

use nalgebra::{Matrix3, Vector3};

use super::*;
use crate::scenario::Scenario;
use crate::sim::State;
use crate::sim::cable::Cable;
use crate::sim::control::ControlSample;
use crate::sim::dynamics::Wrench;
use crate::sim::world::{CableSample, CableSpec, LoadSample, LoadSpec};

fn sample(control: Option<ControlSample>) -> Sample {
    Sample {
        index: 3,
        t: 0.1,
        state: State {
            position: Vector3::new(0.1, -0.2, -1.0 / 3.0),
            ..State::at_rest()
        },
        rotor_rpm: [14_000.5, 14_001.25, 13_999.0, 1.0 / 7.0],
        command: Wrench {
            thrust_total: 0.294_3,
            torque: Vector3::new(1e-5, -2e-5, 1.0 / 3e5),
        },
        control,
        environment: None,
    }
}

fn single(samples: &[Sample]) -> Vec<WorldSample> {
    samples
        .iter()
        .map(|s| WorldSample {
            index: s.index,
            t: s.t,
            vehicles: vec![*s],
            loads: Vec::new(),
            cables: Vec::new(),
            energy_lost: 0.0,
        })
        .collect()
}

/// The file written for `samples` of `world`: its records, header first.
fn written(world: &WorldSpec, samples: &[WorldSample]) -> (String, Vec<csv::StringRecord>) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.csv");
    let mut writer = CsvWriter::create(&path, world).unwrap();
    for s in samples {
        writer.write(s).unwrap();
    }
    let rows = writer.rows();
    writer.finish().unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let records: Vec<csv::StringRecord> = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(text.as_bytes())
        .records()
        .map(Result::unwrap)
        .collect();
    assert_eq!(rows + 1, records.len() as u64);
    (text, records)
}

fn hover_world() -> WorldSpec {
    Scenario::built_in("hover").unwrap().unwrap().world
}

#[test]
fn the_reference_rotor_speeds_and_wrench_follow_the_state_columns() {
    let control = ControlSample {
        reference: Vector3::new(1.0 / 3.0, 2.5, -1.0),
        desired_rotation: Matrix3::identity(),
        position_error: Vector3::zeros(),
        attitude_error: Vector3::zeros(),
        rpm_command: [0.0; 4],
        saturated: [false; 4],
    };
    let samples = single(&[sample(None), sample(Some(control))]);
    let (text, _) = written(&hover_world(), &samples);
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), COLUMNS.join(","));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 2);
    for (row, control) in rows.iter().zip([None, Some(control)]) {
        let s = sample(control);
        assert_eq!(row.len(), COLUMNS.len());
        assert_eq!(row[0], s.t);
        assert_eq!(&row[1..4], s.state.position.as_slice());
        let xd = control.map_or([0.0; 3], |c| c.reference.into());
        // Bit-exact: each number reads back to the same f64.
        assert_eq!(&row[STATE_COLUMNS..STATE_COLUMNS + 3], &xd);
        assert_eq!(&row[STATE_COLUMNS + 3..STATE_COLUMNS + 7], &s.rotor_rpm);
        assert_eq!(row[STATE_COLUMNS + 7], s.command.thrust_total);
        assert_eq!(&row[STATE_COLUMNS + 8..], s.command.torque.as_slice());
    }
}

/// Two drones (one named with a comma, which the file quotes), one load on
/// two cables, one inextensible and one elastic.
fn pair_world() -> WorldSpec {
    let run = hover_world().run(0);
    let load = LoadSpec {
        name: "crate".to_string(),
        mass: 0.01,
        radius: 0.02,
        position: Vector3::new(0.0, 0.0, -0.5),
        velocity: Vector3::zeros(),
    };
    let cable = |name: &str, vehicle, law| CableSpec {
        name: name.to_string(),
        vehicle,
        load: 0,
        length: 0.5,
        law,
    };
    WorldSpec::of_runs(
        &[("left", run.clone()), ("right, rear", run)],
        vec![load],
        vec![
            cable("left-crate", 0, Cable::Inextensible),
            cable(
                "right-crate",
                1,
                Cable::Elastic {
                    stiffness: 40.0,
                    damping: 0.0,
                },
            ),
        ],
    )
}

fn pair_sample(k: u64) -> WorldSample {
    let t = k as f64 / 60.0;
    let mut a = sample(None);
    a.t = t;
    let mut b = a;
    b.state.position.x += 1.0 / 3.0 + t;
    b.state.body_rate = Vector3::new(0.1, 1.0 / 7.0, -2.5e-9);
    WorldSample {
        index: k,
        t,
        vehicles: vec![a, b],
        loads: vec![LoadSample {
            position: Vector3::new(1.0 / 6.0, t.sin(), 1e-300),
            velocity: Vector3::new(-0.1, 0.2 / 3.0, f64::MIN_POSITIVE),
        }],
        cables: vec![
            CableSample {
                tension: 0.0,
                taut: false,
            },
            CableSample {
                tension: 0.098_1 + t / 3.0,
                taut: true,
            },
        ],
        energy_lost: 0.0,
    }
}

#[test]
fn a_world_has_a_row_per_body_and_cable_per_sample_that_reads_back_exactly() {
    let world = pair_world();
    let samples: Vec<WorldSample> = (0..3).map(pair_sample).collect();
    let (_, records) = written(&world, &samples);
    assert_eq!(records[0].iter().collect::<Vec<_>>(), WORLD_COLUMNS);
    assert_eq!(WORLD_COLUMNS[TENSION_COLUMN..], ["tension", "taut"]);
    assert_eq!(WORLD_COLUMNS[world_column(1)], COLUMNS[1]);
    let rows = &records[1..];
    assert_eq!(rows.len(), 3 * 5);
    let num = |field: &str| -> f64 { field.parse().unwrap() };
    for (k, s) in samples.iter().enumerate() {
        let rows = &rows[5 * k..5 * k + 5];
        for row in rows {
            assert_eq!(row.len(), WORLD_COLUMNS.len());
            assert_eq!(num(&row[0]), s.t);
        }
        let names: Vec<(&str, &str)> = rows.iter().map(|r| (&r[1], &r[2])).collect();
        assert_eq!(
            names,
            [
                ("left", KIND_VEHICLE),
                ("right, rear", KIND_VEHICLE),
                ("crate", KIND_LOAD),
                ("left-crate", KIND_CABLE),
                ("right-crate", KIND_CABLE),
            ]
        );
        // Vehicles: every column of a single drone's file, bit for bit, and
        // no cable fields.
        for (row, v) in rows[..2].iter().zip(&s.vehicles) {
            let expected = vehicle_values(v);
            for (c, value) in expected.iter().enumerate().skip(1) {
                assert_eq!(num(&row[world_column(c)]), *value, "column {}", COLUMNS[c]);
            }
            assert_eq!((&row[TENSION_COLUMN], &row[TENSION_COLUMN + 1]), ("", ""));
        }
        // The load: position and velocity, nothing else.
        let load = &rows[2];
        let state: Vec<f64> = (3..9).map(|c| num(&load[c])).collect();
        let l = &s.loads[0];
        let expected: Vec<f64> = l
            .position
            .iter()
            .chain(l.velocity.iter())
            .copied()
            .collect();
        assert_eq!(state, expected);
        assert!((9..WORLD_COLUMNS.len()).all(|c| load[c].is_empty()));
        // The cables: tension and taut, nothing else.
        for (row, (cable, taut)) in rows[3..].iter().zip(s.cables.iter().zip(["0", "1"])) {
            assert!((3..TENSION_COLUMN).all(|c| row[c].is_empty()));
            assert_eq!(num(&row[TENSION_COLUMN]), cable.tension);
            assert_eq!(&row[TENSION_COLUMN + 1], taut);
        }
    }
}

/// An environment with every part that has columns on: a ground at 0.5 m,
/// ground effect, a constant wind and rotor 2 lost at 0.
fn environment() -> crate::sim::environment::Environment {
    use crate::sim::environment::{
        Environment, Ground, Wind, contact::GroundContact, failure::RotorHealth,
        ground_effect::GroundEffect, wind::MeanWind,
    };
    Environment {
        ground: Some(Ground {
            height: 0.5,
            contact: GroundContact::CRAZYFLIE,
        }),
        ground_effect: Some(GroundEffect::gym_crazyflie()),
        wind: Some(Wind {
            mean: MeanWind::Constant(Vector3::new(3.0, -1.0, 0.0)),
            turbulence: None,
        }),
        health: Some(RotorHealth::rotor_lost_at(2, 0.0).unwrap()),
        ..Environment::default()
    }
}

fn environment_sample(k: u64) -> crate::sim::environment::EnvironmentSample {
    crate::sim::environment::EnvironmentSample {
        wind: Vector3::new(3.0 + 1.0 / 3.0, -1.0, k as f64 * 1e-7),
        efficiency: [1.0, 0.0, 0.25, 1.0 / 3.0],
        ground_effect: [1.5, 1.25, 1.0, 1.0 + 1e-9],
        contact_force: Vector3::new(0.01, -0.02, -0.294 - k as f64 / 7.0),
        height: Some(0.5 - 1.0 / 9.0),
    }
}

#[test]
fn environment_columns_follow_only_where_their_part_is_on_and_read_back_exactly() {
    use crate::sim::environment::Environment;
    let full = environment();
    let parts = [
        (
            "wind",
            Environment {
                wind: full.wind.clone(),
                ..Environment::default()
            },
        ),
        (
            "health",
            Environment {
                health: full.health.clone(),
                ..Environment::default()
            },
        ),
        (
            "ground",
            Environment {
                ground: full.ground,
                ..Environment::default()
            },
        ),
        (
            "drag only",
            Environment {
                drag: Some(crate::sim::environment::drag::Drag::CRAZYFLIE_ROTORS),
                ..Environment::default()
            },
        ),
        ("all", full.clone()),
    ];
    for (what, env) in parts {
        let mut world = hover_world();
        world.set_environment(0, env.clone());
        let mut s = sample(None);
        s.environment = Some(environment_sample(3));
        let (_, records) = written(&world, &single(&[s]));
        let header: Vec<&str> = records[0].iter().collect();
        assert_eq!(&header[..COLUMNS.len()], COLUMNS, "{what}");
        let mut expected: Vec<&str> = Vec::new();
        if env.wind.is_some() {
            expected.extend(WIND_COLUMNS);
        }
        if env.health.is_some() {
            expected.extend(EFFICIENCY_COLUMNS);
        }
        if env.ground_effect.is_some() {
            expected.extend(GROUND_EFFECT_COLUMNS);
        }
        if env.ground.is_some() {
            expected.extend(GROUND_COLUMNS);
        }
        assert_eq!(&header[COLUMNS.len()..], expected, "{what}");
        let row = &records[1];
        assert_eq!(row.len(), header.len(), "{what}");
        let e = environment_sample(3);
        let field = |name: &str| -> f64 {
            let i = header.iter().position(|h| *h == name).unwrap();
            row[i].parse().unwrap()
        };
        if env.wind.is_some() {
            let wind = [field("wind_n"), field("wind_e"), field("wind_d")];
            assert_eq!(wind, <[f64; 3]>::from(e.wind));
        }
        if env.health.is_some() {
            let eff = EFFICIENCY_COLUMNS.map(field);
            assert_eq!(eff, e.efficiency);
        }
        if env.ground.is_some() {
            let contact = [field("contact_n"), field("contact_e"), field("contact_d")];
            assert_eq!(contact, <[f64; 3]>::from(e.contact_force));
            assert_eq!(field("height"), e.height.unwrap());
        }
        if env.ground_effect.is_some() {
            assert_eq!(GROUND_EFFECT_COLUMNS.map(field), e.ground_effect);
        }
    }
}

#[test]
fn a_world_s_vehicle_rows_carry_the_environment_columns_and_its_loads_leave_them_empty() {
    let mut world = pair_world();
    world.set_environment(1, environment());
    let mut samples: Vec<WorldSample> = (0..2).map(pair_sample).collect();
    for (k, s) in samples.iter_mut().enumerate() {
        s.vehicles[1].environment = Some(environment_sample(k as u64));
    }
    let (_, records) = written(&world, &samples);
    let extra = EnvironmentColumns::of(&environment()).names();
    assert_eq!(extra.len(), 15);
    let header: Vec<&str> = records[0].iter().collect();
    assert_eq!(&header[..WORLD_COLUMNS.len()], WORLD_COLUMNS);
    assert_eq!(&header[WORLD_COLUMNS.len()..], extra);
    for (k, rows) in records[1..].chunks(5).enumerate() {
        let tail = |r: usize| rows[r].iter().skip(WORLD_COLUMNS.len()).collect::<Vec<_>>();
        // The first drone has no environment, the load and cables none.
        for r in [0, 2, 3, 4] {
            assert!(tail(r).iter().all(|f| f.is_empty()), "row {r}");
        }
        let expected =
            EnvironmentColumns::of(&environment()).fields(Some(&environment_sample(k as u64)));
        assert_eq!(tail(1), expected);
        let wind_n: f64 = tail(1)[0].parse().unwrap();
        assert_eq!(wind_n, environment_sample(k as u64).wind.x);
    }
}

#[test]
fn a_run_with_the_environment_off_writes_today_s_header_and_rows() {
    let (text, _) = written(&hover_world(), &single(&[sample(None)]));
    assert_eq!(text.lines().next().unwrap(), COLUMNS.join(","));
    let (text, _) = written(&pair_world(), &[pair_sample(0)]);
    assert_eq!(text.lines().next().unwrap(), WORLD_COLUMNS.join(","));
    assert!(EnvironmentColumns::of_world(&pair_world()).is_empty());
}
