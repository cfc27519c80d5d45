//! Independent random streams derived from a match seed, so that one purpose drawing more or
//! fewer numbers (e.g. sensor noise switched on) never shifts another (e.g. combat).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// What a random stream is used for; each has its own ChaCha stream of the same seed.
#[derive(Clone, Copy, Debug)]
#[repr(u64)]
pub enum Stream {
    /// Obstacles and spawns.
    Scenario = 1,
    /// Hit rolls.
    Combat = 2,
    /// Message loss.
    Comms = 3,
    /// Sensor noise.
    Noise = 4,
}

/// A ChaCha8 generator for `stream` of `seed`.
pub fn stream(seed: u64, stream: Stream) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream as u64);
    rng
}

/// SplitMix64 finaliser: a well-mixed 64-bit value from `x`.
pub fn mix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// The seed handed to a strategy's own RNG: depends on the match seed and the side only.
pub fn strategy_seed(seed: u64, side: plugins_sdk::Side) -> u64 {
    mix64(seed ^ mix64(0x5157_4152_4d00 + side as u64))
}
