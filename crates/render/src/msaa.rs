//! The MSAA sample counts a picture may ask for ([`super::RenderOptions::msaa`]).

/// Sample counts per pixel the renderer draws with.
pub const MSAA_COUNTS: [u32; 2] = [1, 4];

/// A sample count other than those in [`MSAA_COUNTS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("expected 1 or 4, not {0}")]
pub struct UnsupportedMsaa(pub u32);

/// `samples` if the renderer draws with that many per pixel.
pub fn check_msaa(samples: u32) -> Result<u32, UnsupportedMsaa> {
    if MSAA_COUNTS.contains(&samples) {
        Ok(samples)
    } else {
        Err(UnsupportedMsaa(samples))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_one_and_four_samples_are_accepted() {
        assert_eq!(check_msaa(1), Ok(1));
        assert_eq!(check_msaa(4), Ok(4));
        for refused in [0, 2, 3, 8] {
            assert_eq!(check_msaa(refused), Err(UnsupportedMsaa(refused)));
        }
        assert_eq!(UnsupportedMsaa(2).to_string(), "expected 1 or 4, not 2");
    }
}
