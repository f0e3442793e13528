//! Numbers as the pictures print them, the one formatter for the frames'
//! legend and the still's title and legend.

/// Magnitudes from which on a number is written as mantissa and exponent:
/// 1e308 is "1e308", not 309 digits; 1e-7 is "1e-7", not "0".
const PLAIN_LARGEST: f64 = 1e9;
const PLAIN_SMALLEST: f64 = 1e-6;

/// A number without trailing zeros, to at most six decimals: 0.5, 2,
/// 0.000833; very large and very small magnitudes with an exponent
/// (2.5e12, 1e-7); "inf", "NaN" as they are.
pub fn trim_number(v: f64) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    if v != 0.0 && !(PLAIN_SMALLEST..PLAIN_LARGEST).contains(&v.abs()) {
        return exponent(v, 6);
    }
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Three significant figures: 0.362, 2.1, 140; 1.23e12 beyond a billion.
pub fn significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return trim_number(v);
    }
    if !(PLAIN_SMALLEST..PLAIN_LARGEST).contains(&v.abs()) {
        return exponent(v, 2);
    }
    let decimals = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// `v` as mantissa (at most `decimals` decimals, no trailing zeros) and exponent.
fn exponent(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$e}");
    match s.split_once('e') {
        Some((mantissa, power)) if mantissa.contains('.') => {
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            format!("{mantissa}e{power}")
        }
        _ => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_numbers_lose_their_trailing_zeros() {
        assert_eq!(trim_number(0.5), "0.5");
        assert_eq!(trim_number(2.0), "2");
        assert_eq!(trim_number(0.000833), "0.000833");
        assert_eq!(trim_number(-0.0), "0");
        assert_eq!(trim_number(-1e-9 + 1e-9), "0");
        assert_eq!(significant(0.3621), "0.362");
        assert_eq!(significant(2.1), "2.1");
        assert_eq!(significant(140.2), "140");
    }

    #[test]
    fn huge_and_tiny_numbers_print_with_an_exponent() {
        // Symptom: 1e308 was printed with 309 digits. Cause: fixed-point format.
        assert_eq!(trim_number(1e308), "1e308");
        assert_eq!(trim_number(-2.5e12), "-2.5e12");
        assert_eq!(trim_number(1e-7), "1e-7");
        assert_eq!(significant(1.234e15), "1.23e15");
        assert_eq!(trim_number(f64::INFINITY), "inf");
        assert_eq!(significant(f64::NAN), "NaN");
    }
}
