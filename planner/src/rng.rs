//! A small deterministic pseudo-random number generator of our own.
//!
//! Every random choice of the project (generators, planner restarts, test strategies) takes
//! an explicit seed and draws from an [`Rng`], so that the same seed gives byte-identical
//! output on every platform and in every future version.
//!
//! The generator is a xoshiro256**-style state machine (256 bits of state, rotate/shift/xor
//! update, output scrambled by `rotl(s1 * 5, 7) * 9`), seeded by expanding the 64-bit seed
//! with the SplitMix64 sequence (which never yields the all-zero state for four consecutive
//! outputs). **Stability contract:** the sequence produced for a seed is frozen; the test
//! `seed_7_sequence_is_pinned` fails if it ever changes. Derived operations
//! ([`Rng::below`], [`Rng::shuffle`], [`Rng::choose`]) are frozen too: they consume the
//! sequence in a documented way.

/// A seeded deterministic pseudo-random number generator (not cryptographic).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rng {
    s: [u64; 4],
}

/// One step of SplitMix64: advances `state` and returns the mixed output.
#[inline]
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    /// The generator for `seed`. Any seed (including 0) is fine.
    pub fn new(seed: u64) -> Rng {
        let mut sm = seed;
        let s = [
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
        ];
        Rng { s }
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let out = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        out
    }

    /// A uniformly distributed integer in `0..n`, without bias (multiply-and-reject: the
    /// high half of `next_u64() * n` is the result unless the low half falls in the
    /// `2^64 mod n` values that would bias it, in which case another draw is made).
    ///
    /// # Panics
    /// If `n == 0` (the range is empty).
    #[inline]
    pub fn below(&mut self, n: u64) -> u64 {
        assert!(n > 0, "Rng::below(0): empty range");
        let threshold = n.wrapping_neg() % n;
        loop {
            let m = (self.next_u64() as u128) * (n as u128);
            if (m as u64) >= threshold {
                return (m >> 64) as u64;
            }
        }
    }

    /// [`Rng::below`] for indices: uniform in `0..n`.
    ///
    /// # Panics
    /// If `n == 0`.
    #[inline]
    pub fn index(&mut self, n: usize) -> usize {
        self.below(n as u64) as usize
    }

    /// A uniform integer in the inclusive range `lo..=hi`.
    ///
    /// # Panics
    /// If `lo > hi`.
    pub fn range_inclusive(&mut self, lo: u64, hi: u64) -> u64 {
        assert!(lo <= hi, "Rng::range_inclusive({lo}, {hi}): empty range");
        match (hi - lo).checked_add(1) {
            Some(span) => lo + self.below(span),
            None => self.next_u64(),
        }
    }

    /// `true` with probability `num / den` (exactly, using [`Rng::below`]).
    ///
    /// # Panics
    /// If `den == 0`.
    pub fn chance(&mut self, num: u64, den: u64) -> bool {
        self.below(den) < num
    }

    /// Shuffles `xs` uniformly in place (Fisher–Yates from the back: for `i = len-1 .. 1`,
    /// swap `xs[i]` with `xs[below(i+1)]`).
    pub fn shuffle<T>(&mut self, xs: &mut [T]) {
        for i in (1..xs.len()).rev() {
            let j = self.index(i + 1);
            xs.swap(i, j);
        }
    }

    /// A uniformly chosen element, `None` for an empty slice (which draws nothing).
    pub fn choose<'a, T>(&mut self, xs: &'a [T]) -> Option<&'a T> {
        if xs.is_empty() {
            None
        } else {
            Some(&xs[self.index(xs.len())])
        }
    }

    /// An independent generator derived from this one (seeded with its next output), for
    /// giving a sub-task its own stream.
    pub fn fork(&mut self) -> Rng {
        Rng::new(self.next_u64())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sequence for seed 7 is frozen: generated files must stay byte-identical.
    #[test]
    fn seed_7_sequence_is_pinned() {
        let mut r = Rng::new(7);
        let got: Vec<u64> = (0..4).map(|_| r.next_u64()).collect();
        assert_eq!(got, PINNED_SEED_7);
        let mut r = Rng::new(7);
        let idx: Vec<u64> = (0..8).map(|_| r.below(10)).collect();
        assert_eq!(idx, PINNED_SEED_7_BELOW_10);
    }

    const PINNED_SEED_7: [u64; 4] = [
        12923355070828475994,
        5142052590334782674,
        15488392906492639638,
        18098058644649177664,
    ];
    const PINNED_SEED_7_BELOW_10: [u64; 8] = [7, 2, 8, 9, 9, 8, 0, 1];

    /// The state update and scrambler follow xoshiro256**: from state `[1, 2, 3, 4]` its
    /// published first outputs are 11520, 0, 1509978240, 1215971899390074240.
    #[test]
    fn xoshiro_core_matches_reference_outputs() {
        let mut r = Rng { s: [1, 2, 3, 4] };
        let got: Vec<u64> = (0..4).map(|_| r.next_u64()).collect();
        assert_eq!(got, [11520, 0, 1509978240, 1215971899390074240]);
    }

    #[test]
    fn splitmix_matches_reference_values() {
        // SplitMix64 from state 0: the published first output of the algorithm.
        let mut s = 0u64;
        assert_eq!(splitmix64(&mut s), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn below_is_in_range_and_roughly_uniform() {
        let mut r = Rng::new(1);
        let mut counts = [0usize; 7];
        for _ in 0..70_000 {
            let v = r.below(7);
            assert!(v < 7);
            counts[v as usize] += 1;
        }
        for c in counts {
            assert!((9_000..11_000).contains(&c), "{counts:?}");
        }
        assert_eq!(r.below(1), 0);
        let big = 3 * (1u64 << 62);
        for _ in 0..100 {
            assert!(r.below(big) < big);
        }
    }

    #[test]
    fn shuffle_is_a_permutation_and_seeded() {
        let mut a: Vec<u32> = (0..50).collect();
        let mut b = a.clone();
        Rng::new(3).shuffle(&mut a);
        Rng::new(3).shuffle(&mut b);
        assert_eq!(a, b);
        assert_ne!(a, (0..50).collect::<Vec<_>>());
        let mut sorted = a.clone();
        sorted.sort();
        assert_eq!(sorted, (0..50).collect::<Vec<_>>());
        let mut c: Vec<u32> = (0..50).collect();
        Rng::new(4).shuffle(&mut c);
        assert_ne!(a, c);
    }

    #[test]
    fn choose_and_ranges() {
        let mut r = Rng::new(9);
        let empty: [u8; 0] = [];
        assert_eq!(r.choose(&empty), None);
        let xs = [10, 20, 30];
        for _ in 0..20 {
            assert!(xs.contains(r.choose(&xs).unwrap()));
            let v = r.range_inclusive(5, 8);
            assert!((5..=8).contains(&v));
        }
        let _ = r.range_inclusive(0, u64::MAX);
        assert!(!r.chance(0, 5));
        assert!(r.chance(5, 5));
        let mut f = r.fork();
        assert_ne!(f.next_u64(), r.next_u64());
    }
}
