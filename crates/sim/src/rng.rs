//! The one random generator behind every seeded draw (Dryden turbulence,
//! a sweep's random cases): xoshiro256++ (Blackman and Vigna), seeded
//! through splitmix64, so that a seed repeats exactly on every machine.

/// splitmix64: one step of the sequence from `state`.
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// xoshiro256++.
#[derive(Debug, Clone, PartialEq)]
pub struct Xoshiro256pp {
    s: [u64; 4],
}

impl Xoshiro256pp {
    /// The generator whose state is the next four splitmix64 outputs from
    /// `seed`.
    pub fn seeded(seed: u64) -> Self {
        let mut x = seed;
        Xoshiro256pp {
            s: [(); 4].map(|()| splitmix64(&mut x)),
        }
    }

    /// The generator in state `s` (the reference's own test vectors).
    pub fn from_state(s: [u64; 4]) -> Self {
        Xoshiro256pp { s }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xoshiro_matches_the_reference_sequence() {
        // The reference implementation seeded with s = [1, 2, 3, 4].
        let mut r = Xoshiro256pp::from_state([1, 2, 3, 4]);
        let first: Vec<u64> = (0..3).map(|_| r.next_u64()).collect();
        assert_eq!(first, [41943041, 58720359, 3588806011781223]);
    }
}
