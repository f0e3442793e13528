//! The `[controller]` reader's law keys: a law's own gains and settings,
//! with a test law of its own (no firmware law is needed), and the rate of
//! a law that runs at one rate only.

use nalgebra::Vector3;
use serde::Deserialize;
use toml::Spanned;

use super::LawKeys;
use crate::scenario::file::Reader;
use crate::scenario::format::FileController;
use crate::sim::control::{ControlRate, Gain, GainBound};

/// A law with a three-axis gain, a one-value gain and a bounded setting,
/// which records what it is given.
#[derive(Default)]
struct TestLaw {
    set: Vec<(&'static str, Vector3<f64>)>,
}

const GAINS: &[Gain] = &[Gain::three("pos_kp"), Gain::one("thrust_base")];
const SETTINGS: &[Gain] = &[Gain::one("battery_voltage")];

impl LawKeys for TestLaw {
    fn gains(&self) -> &'static [Gain] {
        GAINS
    }
    fn settings(&self) -> &'static [Gain] {
        SETTINGS
    }
    fn gain_bound(&self, name: &str) -> Option<GainBound> {
        (name == "battery_voltage").then_some(GainBound {
            min: 0.0,
            max: 5.0,
            unit: "V",
        })
    }
    fn set_gain(&mut self, name: &str, value: Vector3<f64>) -> bool {
        let Some(g) = GAINS.iter().chain(SETTINGS).find(|g| g.name == name) else {
            return false;
        };
        self.set.push((g.name, value));
        true
    }
}

#[derive(Deserialize)]
struct File {
    controller: Spanned<FileController>,
}

/// The `[controller]` table of type "test" with `lines` in it (from line 3).
fn text(lines: &str) -> String {
    format!("duration = 1\n[controller]\ntype = \"test\"\n{lines}\n")
}

fn read(lines: &str) -> Result<Vec<(&'static str, Vector3<f64>)>, String> {
    let text = text(lines);
    let file: File = toml::from_str(&text).map_err(|e| e.to_string())?;
    let reader = Reader::new("bad.toml", &text);
    let mut law = TestLaw::default();
    let c = file.controller.get_ref();
    reader
        .law_keys(&mut law, c.kind.get_ref(), &c.law_keys)
        .map_err(|e| e.to_string())?;
    Ok(law.set)
}

fn refused(lines: &str, needles: &[&str]) {
    let e = read(lines).expect_err(lines);
    for needle in needles {
        assert!(e.contains(needle), "{lines}: {e:?} lacks {needle:?}");
    }
}

#[test]
fn a_laws_own_gains_and_settings_are_read_in_their_shapes() {
    let mut set =
        read("pos_kp = [1, 2, 3.5]\nthrust_base = 36000\nbattery_voltage = 3.9\n").unwrap();
    set.sort_by_key(|(name, _)| *name);
    assert_eq!(
        set,
        [
            ("battery_voltage", Vector3::repeat(3.9)),
            ("pos_kp", Vector3::new(1.0, 2.0, 3.5)),
            ("thrust_base", Vector3::repeat(36000.0)),
        ]
    );
    // One number for a three-axis gain is every axis.
    assert_eq!(
        read("pos_kp = 2").unwrap(),
        [("pos_kp", Vector3::repeat(2.0))]
    );
    // The common keys are not the law's.
    assert_eq!(read("min_rpm = 5000\nrate = 1000").unwrap(), []);
}

#[test]
fn an_unknown_key_names_the_laws_keys() {
    refused(
        "pos_kq = 1",
        &[
            "bad.toml:4:10",
            "`controller.pos_kq`",
            "\"test\" controller",
            "type, rate, min_rpm, max_rpm, motor_time_constant, initial_rpm, pos_kp, thrust_base, battery_voltage",
        ],
    );
}

#[test]
fn a_value_of_the_wrong_shape_says_what_was_expected() {
    for (line, found) in [
        (
            "thrust_base = [1, 2, 3]",
            "expected a number, found an array of 3 entries",
        ),
        (
            "pos_kp = [1, 2]",
            "expected a number or an array of 3 numbers, found an array of 2 entries",
        ),
        ("pos_kp = \"x\"", "found a string"),
        ("thrust_base = true", "found a boolean"),
        ("pos_kp = [1, \"a\", 2]", "an entry that is not a number"),
    ] {
        refused(
            line,
            &[
                "bad.toml:4:",
                &format!("`controller.{}`", line.split(' ').next().unwrap()),
                found,
            ],
        );
    }
}

#[test]
fn a_value_that_is_not_finite_or_out_of_the_laws_bound_is_refused() {
    refused(
        "battery_voltage = 6",
        &["bad.toml:4:19", "`controller.battery_voltage`", "5 V"],
    );
    refused(
        "battery_voltage = -1",
        &["`controller.battery_voltage`", "negative"],
    );
    refused(
        "pos_kp = [1, nan, 1]",
        &["bad.toml:4:10", "`controller.pos_kp`", "axis 2", "finite"],
    );
    refused("thrust_base = inf", &["`controller.thrust_base`", "finite"]);
    // Unbounded gains take any finite number.
    assert!(read("thrust_base = -1e300").is_ok());
}

#[test]
fn a_law_with_one_rate_gets_it_and_refuses_another() {
    let text = text("rate = 500");
    let file: File = toml::from_str(&text).unwrap();
    let reader = Reader::new("bad.toml", &text);
    let given = file.controller.get_ref().rate.as_ref();
    assert_eq!(
        reader.law_rate(None, Some(1000), "test").unwrap(),
        ControlRate::Hz(1000)
    );
    assert_eq!(
        reader.law_rate(None, None, "test").unwrap(),
        ControlRate::DEFAULT
    );
    assert_eq!(
        reader.law_rate(given, None, "test").unwrap(),
        ControlRate::Hz(500)
    );
    assert_eq!(
        reader.law_rate(given, Some(500), "test").unwrap(),
        ControlRate::Hz(500)
    );
    let e = reader
        .law_rate(given, Some(1000), "test")
        .unwrap_err()
        .to_string();
    for needle in [
        "bad.toml:4:8",
        "`controller.rate`",
        "runs at 1000 Hz only",
        "rate = 1000",
    ] {
        assert!(e.contains(needle), "{e}");
    }
}

/// A geometric closed loop with `lines` added to its `[controller]`.
fn geometric(lines: &str) -> String {
    format!(
        "duration = 0.5\n[controller]\ntype = \"geometric\"\n{lines}\n[reference]\ntype = \"setpoint\"\nposition = [0, 0, -1]\n"
    )
}

#[test]
fn geometric_gains_read_as_they_always_did() {
    use crate::scenario::Scenario;
    let parsed = Scenario::parse("g.toml", &geometric("kx = [1, 2, 3]\nkw = 0.5"), "g").unwrap();
    let closed = parsed.world.vehicles[0].controller.clone().unwrap();
    assert_eq!(closed.law.name(), "geometric");
    assert_eq!(closed.law.gain("kx"), Some(Vector3::new(1.0, 2.0, 3.0)));
    assert_eq!(closed.law.gain("kw"), Some(Vector3::repeat(0.5)));
    assert_eq!(closed.rate, ControlRate::DEFAULT);
    // Its bounds and messages are the format's own fields'.
    let e = Scenario::parse("bad.toml", &geometric("kx = 1e10"), "g")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.toml:4:6") && e.contains("`controller.kx`") && e.contains("1e9 N/m"),
        "{e}"
    );
    // A key it does not have is refused with its keys.
    let e = Scenario::parse("bad.toml", &geometric("pos_kp = 1"), "g")
        .unwrap_err()
        .to_string();
    for needle in [
        "bad.toml:4:10",
        "`controller.pos_kp`",
        "\"geometric\"",
        "initial_rpm, kx, kv, kr, kw",
    ] {
        assert!(e.contains(needle), "{e}");
    }
}
