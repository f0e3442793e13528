//! The `[relaxed_hover]` scenario table and the `relaxed-hover` built-in
//! through the real binary in a temporary folder, and its bad tables
//! through the library's reader.

use crate::common;

use common::{refused_parse, refused_scenario as refused, run_in, stderr};

/// The CSV at `path`: its header and its rows as numbers.
fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn relaxed_hover_csv_rows_show_constant_body_rates_and_altitude() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &["--scenario", "relaxed-hover", "--csv", "r.csv"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let (header, rows) = read_csv(&dir.path().join("r.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (wx, wy, wz, x, y, z) = (
        col("wx"),
        col("wy"),
        col("wz"),
        col("x"),
        col("y"),
        col("z"),
    );
    // 4 s at 120 samples a second, t = 0 included.
    assert_eq!(rows.len(), 481);
    let first = &rows[0];
    let rate = (first[wx].powi(2) + first[wy].powi(2) + first[wz].powi(2)).sqrt();
    assert!((rate - 48.1455).abs() < 1e-3, "spin rate {rate} rad/s");
    assert_eq!(first[z], -1.0);
    let (mut x_span, mut y_span) = ((f64::MAX, f64::MIN), (f64::MAX, f64::MIN));
    for row in &rows {
        for c in [wx, wy, wz] {
            assert!((row[c] - first[c]).abs() < 1e-9, "{}: {row:?}", header[c]);
        }
        assert!((row[z] + 1.0).abs() < 1e-9, "z {}", row[z]);
        assert_eq!(row[col("rpm2")], 0.0, "rotor 2 is lost");
        assert_eq!(row[col("rpm1")], row[col("rpm3")]);
        x_span = (x_span.0.min(row[x]), x_span.1.max(row[x]));
        y_span = (y_span.0.min(row[y]), y_span.1.max(row[y]));
    }
    // The centre of mass runs on its 1.5 mm circle (3 mm across) meanwhile.
    for (lo, hi) in [x_span, y_span] {
        assert!((hi - lo - 3.014e-3).abs() < 1e-5, "{lo} {hi}");
    }
}

const TABLE: &str = "[relaxed_hover]\nlost_rotor = 2\n";

#[test]
fn a_bad_relaxed_hover_table_is_refused_with_its_line() {
    refused(
        "duration = 1.0\n[relaxed_hover]\nlost_rotor = 5\n",
        &[],
        &[
            "bad.toml:3:14",
            "`relaxed_hover.lost_rotor`",
            "1, 2, 3 or 4",
            "5",
        ],
    );
    refused_parse(
        "duration = 1.0\n[relaxed_hover]\nlost_rotor = 2\nratio = -1\n",
        &["bad.toml:4:9", "`relaxed_hover.ratio`", "-1"],
    );
    // Mueller & D'Andrea's own ratio needs aerodynamic yaw drag this model lacks.
    refused_parse(
        "duration = 1.0\n[relaxed_hover]\nlost_rotor = 2\nratio = 0.5\n",
        &["bad.toml:4:9", "`relaxed_hover`", "no relaxed hover", "rpm"],
    );
    refused_parse(
        "duration = 1.0\n[relaxed_hover]\nlost_rotor = 2\nmax_rpm = 20000\n",
        &["bad.toml:2:1", "rotor 4 would need", "20000 rpm"],
    );
    refused_parse(
        "duration = 1.0\n[relaxed_hover]\nlost_rotor = 2\nspeed = 3\n",
        &["bad.toml:4:1", "relaxed_hover", "speed"],
    );
}

#[test]
fn relaxed_hover_with_the_tables_it_replaces_is_refused_naming_both() {
    for (other, line) in [
        ("[rotors]\nrpm = [1, 1, 1, 1]\n", 2),
        ("[initial]\nangular_velocity = [0, 0, 1]\n", 2),
        (
            "[controller]\ntype = \"geometric\"\n[reference]\ntype = \"setpoint\"\nposition = [0, 0, 0]\n",
            2,
        ),
    ] {
        let key = &other[1..other.find(']').unwrap()];
        let body = format!("duration = 1.0\n{other}{TABLE}");
        let err = refused_parse(
            &body,
            &[
                &format!("bad.toml:{line}:"),
                &format!("`{key}`"),
                &format!("`[relaxed_hover]` (line {})", other.lines().count() + 2),
            ],
        );
        eprintln!("{err}");
    }
    let world = format!(
        "duration = 1.0\n{TABLE}[[vehicle]]\nname = \"a\"\n[vehicle.rotors]\nrpm = [0, 0, 0, 0]\n"
    );
    refused_parse(
        &world,
        &["bad.toml:", "`[relaxed_hover]` (line 2)", "[[vehicle]]"],
    );
}
