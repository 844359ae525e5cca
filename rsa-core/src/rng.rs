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

/// A standard normal sample (Box-Muller).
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
