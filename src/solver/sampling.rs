//! Deterministic sequences: the low-discrepancy start configurations of Section IV-B (Halton),
//! and a small seeded generator for test sets and benchmarks.

/// The first primes, the Halton bases of the first joints.
const PRIMES: [u32; 16] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];

/// The radical inverse of `index` in `base`: the `index`-th Halton coordinate, in [0, 1).
#[must_use]
pub fn radical_inverse(mut index: u64, base: u32) -> f64 {
    let b = u64::from(base);
    let inv = 1.0 / f64::from(base);
    let mut scale = inv;
    let mut out = 0.0;
    while index > 0 {
        out += (index % b) as f64 * scale;
        index /= b;
        scale *= inv;
    }
    out
}

/// Point `index` of the Halton sequence in `dims` dimensions (one prime base per dimension;
/// beyond 16 dimensions the bases repeat).
pub fn halton(index: u64, dims: usize) -> impl Iterator<Item = f64> {
    (0..dims).map(move |d| radical_inverse(index, PRIMES[d % PRIMES.len()]))
}

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny, seedable, portable generator. Not for
/// cryptography; used to make reproducible test sets on every target.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 24 random bits.
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    /// Uniform in [lo, hi].
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        (lo + (hi - lo) * self.next_f32()).clamp(lo, hi)
    }
}
