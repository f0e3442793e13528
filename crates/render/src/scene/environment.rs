//! The wind's words: its speed, written at the tail of its
//! arrow at the drone (`physics`), e.g. `wind 3.2 m/s`.

use nalgebra::Vector3;

/// The wind's text: its speed to 0.1 m/s.
pub fn wind_text(wind: Vector3<f64>) -> String {
    let speed = wind.norm();
    if speed.is_finite() {
        format!("wind {speed:.1} m/s")
    } else {
        "wind not finite".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wind_is_written_to_a_tenth_of_a_metre_a_second() {
        assert_eq!(wind_text(Vector3::new(3.0, 0.0, 1.0)), "wind 3.2 m/s");
        assert_eq!(wind_text(Vector3::repeat(f64::NAN)), "wind not finite");
    }
}
