//! Jacobi's elliptic functions and the complete elliptic integral of the
//! first kind, by the arithmetic-geometric mean (Abramowitz & Stegun 16.4
//! and 17.6): the torque-free asymmetric body's rates follow them
//! (`shared/physics.md`, exact solution 6). The parameter is `m = k^2`.

/// AGM iterations at most: each squares the relative gap `c/a`, so from
/// any `m < 1 - 1e-300` six suffice to reach roundoff; 40 is a bound, not
/// a count.
const MAX_ITERATIONS: usize = 40;

/// Complete elliptic integral of the first kind, `K(m) = pi / (2 AGM(1,
/// sqrt(1 - m)))`, for `0 <= m < 1`.
pub fn complete_k(m: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - m).sqrt());
    for _ in 0..MAX_ITERATIONS {
        if (a - b).abs() <= f64::EPSILON * a {
            break;
        }
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    std::f64::consts::PI / (a + b)
}

/// `(sn, cn, dn)(u | m)` for `0 <= m <= 1`, by the descending Landen
/// (AGM) scale: `phi_N = 2^N a_N u`, then `phi_{n-1} = (phi_n +
/// asin(c_n / a_n sin phi_n)) / 2`, and `sn = sin phi_0`, `cn = cos
/// phi_0`, `dn = sqrt(1 - m sn^2)` (positive for real `u` and `m < 1`;
/// A&S's `cos phi_0 / cos(phi_1 - phi_0)` is 0/0 at `u = K`). At `m = 1`,
/// where the scale does not converge, the limits `tanh`, `sech`, `sech`.
pub fn jacobi(u: f64, m: f64) -> (f64, f64, f64) {
    if m >= 1.0 {
        let sech = 1.0 / u.cosh();
        return (u.tanh(), sech, sech);
    }
    let mut a = [0.0f64; MAX_ITERATIONS + 1];
    let mut c = [0.0f64; MAX_ITERATIONS + 1];
    a[0] = 1.0;
    let mut b = (1.0 - m).sqrt();
    c[0] = m.sqrt();
    let mut n = 0;
    while n < MAX_ITERATIONS && c[n].abs() > f64::EPSILON * a[n] {
        a[n + 1] = 0.5 * (a[n] + b);
        c[n + 1] = 0.5 * (a[n] - b);
        b = (a[n] * b).sqrt();
        n += 1;
    }
    let mut phi = 2f64.powi(n as i32) * a[n] * u;
    for i in (1..=n).rev() {
        phi = 0.5 * (phi + (c[i] / a[i] * phi.sin()).asin());
    }
    let sn = phi.sin();
    (sn, phi.cos(), (1.0 - m * sn * sn).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limits_are_the_circular_and_hyperbolic_functions() {
        for u in [0.0, 0.3, 1.7, -2.4, 10.0] {
            let (sn, cn, dn) = jacobi(u, 0.0);
            assert_eq!((sn, cn, dn), (f64::sin(u), f64::cos(u), 1.0));
            let (sn, cn, dn) = jacobi(u, 1.0);
            let sech = 1.0 / f64::cosh(u);
            assert!((sn - u.tanh()).abs() < 1e-15, "{u}: {sn}");
            assert!((cn - sech).abs() < 1e-15 && (dn - sech).abs() < 1e-15);
        }
        assert_eq!(complete_k(0.0), std::f64::consts::FRAC_PI_2);
    }

    #[test]
    fn identities_and_quarter_period_hold() {
        // sn^2 + cn^2 = 1, dn^2 + m sn^2 = 1, sn(K) = 1, period 4K, and
        // d sn/du = cn dn (central difference at 1e-5: error ~1e-10).
        for m in [0.1, 0.5, 0.9, 0.999] {
            let k = complete_k(m);
            let (sn, cn, dn) = jacobi(k, m);
            assert!(
                (sn - 1.0).abs() < 1e-14 && cn.abs() < 1e-7,
                "m={m}: {sn} {cn}"
            );
            assert!((dn - (1.0 - m).sqrt()).abs() < 1e-12, "m={m}: dn(K) {dn}");
            for u in [0.2, 1.1, 2.5, 7.3] {
                let (sn, cn, dn) = jacobi(u, m);
                assert!((sn * sn + cn * cn - 1.0).abs() < 1e-15);
                assert!((dn * dn + m * sn * sn - 1.0).abs() < 1e-15);
                let (later, _, _) = jacobi(u + 4.0 * k, m);
                assert!((later - sn).abs() < 1e-12, "m={m} u={u}");
                let h = 1e-5;
                let slope = (jacobi(u + h, m).0 - jacobi(u - h, m).0) / (2.0 * h);
                assert!((slope - cn * dn).abs() < 1e-9, "m={m} u={u}");
            }
        }
        // A tabulated value: K(1/2) = 1.854074677301372 (A&S table 17.1).
        assert!((complete_k(0.5) - 1.854_074_677_301_372).abs() < 1e-15);
    }
}
