//! The random draws' streams, from the shared generator
//! ([`crate::sim::rng`]: xoshiro256++ seeded through splitmix64). Each
//! case has its own stream, made from the sweep's seed and the case's
//! index, so that case i draws the same numbers
//! whichever shard or thread runs it, and on every machine.

use crate::sim::rng::{Xoshiro256pp, splitmix64};

/// A case's stream.
#[derive(Debug, Clone)]
pub struct Rng {
    bits: Xoshiro256pp,
}

impl Rng {
    /// The stream of case `index` of a sweep seeded with `seed`.
    pub fn for_case(seed: u64, index: u64) -> Rng {
        let mut key = seed;
        let a = splitmix64(&mut key);
        let state = a ^ splitmix64(&mut index.clone());
        Rng {
            bits: Xoshiro256pp::seeded(state),
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.bits.next_u64()
    }

    /// Uniform on [0, 1), 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal (Box-Muller, one of the pair).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.unit(); // (0, 1]: its log is finite
        let u2 = self.unit();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_case_has_its_own_repeatable_stream() {
        let a: Vec<u64> = (0..4).map(|_| Rng::for_case(7, 3).next_u64()).collect();
        assert!(a.iter().all(|&x| x == a[0]));
        assert_ne!(
            Rng::for_case(7, 3).next_u64(),
            Rng::for_case(7, 4).next_u64()
        );
        assert_ne!(
            Rng::for_case(7, 3).next_u64(),
            Rng::for_case(8, 3).next_u64()
        );
        let mut r = Rng::for_case(1, 0);
        let n = 20_000;
        let mean = (0..n).map(|_| r.normal()).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((0..n).map(|_| r.unit()).all(|u| (0.0..1.0).contains(&u)));
    }
}
