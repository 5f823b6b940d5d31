//! Counter-based Gaussian noise: a value is a pure function of `(seed,
//! index)`, so parallel rendering draws exactly what serial rendering draws.

/// SplitMix64 finaliser (Steele, Lea and Flood 2014): a bijective 64-bit mix.
#[inline]
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform in `(0, 1]` from 53 random bits.
#[inline]
fn unit_open0(bits: u64) -> f64 {
    ((bits >> 11) as f64 + 1.0) * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal sample keyed by `(seed, index)` (Box-Muller on two
/// independent SplitMix64 outputs).
#[inline]
pub fn gaussian(seed: u64, index: u64) -> f64 {
    let a = splitmix64(seed ^ splitmix64(index.wrapping_mul(2)));
    let b = splitmix64(seed ^ splitmix64(index.wrapping_mul(2).wrapping_add(1)));
    let u1 = unit_open0(a);
    let u2 = unit_open0(b);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_has_unit_moments() {
        let n = 200_000u64;
        let (mut s, mut s2) = (0.0, 0.0);
        for i in 0..n {
            let g = gaussian(42, i);
            s += g;
            s2 += g * g;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.02, "var {var}");
    }

    #[test]
    fn different_seeds_differ() {
        assert_ne!(gaussian(1, 5), gaussian(2, 5));
        assert_eq!(gaussian(1, 5), gaussian(1, 5));
    }
}
