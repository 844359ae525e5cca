//! Seeding: one deterministic random stream per component, derived from the run seed.

use rand::SeedableRng;

/// The random generator used everywhere in rsa (ChaCha8: fast, portable, serialisable).
pub type Rng = rand_chacha::ChaCha8Rng;

/// A stream for the component `name` of a run seeded with `seed`. Streams of different names are
/// independent, so adding a component never shifts the random numbers of another.
pub fn stream(seed: u64, name: &str) -> Rng {
    // FNV-1a of the name, mixed with the seed by splitmix64.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    Rng::seed_from_u64(splitmix64(seed ^ h))
}

fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = x;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A standard normal sample (Box-Muller). rand_distr's ziggurat was measured as a replacement
/// (4 % more SAC updates per CPU-second at 128x128, docs/benchmarks.md) and not adopted: it changes
/// every stream, and `rsa-models/tests/neural_recorded.rs` pins SAC to values recorded from the burn
/// reference with this stream, which can no longer be re-recorded.
pub fn normal(rng: &mut Rng) -> f32 {
    use rand::RngExt;
    let u1: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let u2: f64 = rng.random::<f64>();
    ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()) as f32
}

/// A uniform sample in `[low, high)`.
pub fn uniform(rng: &mut Rng, low: f32, high: f32) -> f32 {
    use rand::RngExt;
    low + (high - low) * rng.random::<f32>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn normal_samples_have_the_standard_normal_moments_and_tails() {
        let mut rng = stream(7, "normal");
        let n = 200_000;
        let z: Vec<f64> = (0..n).map(|_| f64::from(normal(&mut rng))).collect();
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64;
        let kurt = z.iter().map(|v| (v - mean).powi(4)).sum::<f64>() / n as f64 / (var * var);
        // Standard errors at n = 200k: mean 0.0022, variance 0.0032, kurtosis 0.011.
        assert_abs_diff_eq!(mean, 0.0, epsilon = 0.01);
        assert_abs_diff_eq!(var, 1.0, epsilon = 0.015);
        assert_abs_diff_eq!(kurt, 3.0, epsilon = 0.06);
        // P(|z| > 2) = 4.55 % and P(|z| > 3) = 0.27 % for N(0, 1).
        let beyond = |t: f64| z.iter().filter(|v| v.abs() > t).count() as f64 / n as f64;
        assert_abs_diff_eq!(beyond(2.0), 0.0455, epsilon = 0.002);
        assert_abs_diff_eq!(beyond(3.0), 0.0027, epsilon = 0.0004);
        // The stream is the seed's: the same seed and name give the same samples.
        let mut again = stream(7, "normal");
        assert!(z[..100].iter().all(|&v| v == f64::from(normal(&mut again))));
    }
}
