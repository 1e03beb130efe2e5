//! A small seeded generator for Monte Carlo work: xoshiro256** (Blackman & Vigna 2018,
//! <https://prng.di.unimi.it/>) seeded through SplitMix64, as its authors recommend.
//! Written here rather than taken from `rand` so that a seed means the same stream forever,
//! whatever crate versions do.

/// xoshiro256** generator.
#[derive(Clone, Debug)]
pub struct Rng {
    s: [u64; 4],
}

fn splitmix64(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    pub fn seed(seed: u64) -> Self {
        let mut x = seed;
        Rng {
            s: [
                splitmix64(&mut x),
                splitmix64(&mut x),
                splitmix64(&mut x),
                splitmix64(&mut x),
            ],
        }
    }

    pub fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// The generator of sample `index` of a campaign seeded with `master`: its own stream,
    /// independent of how many samples there are, which thread draws them, or how the
    /// campaign is sharded. The state is SplitMix64 seeded with a mix of both keys (the
    /// seeding xoshiro's authors recommend, applied to a per-sample key), so streams of
    /// neighbouring indices share no state words.
    pub fn for_sample(master: u64, index: u64) -> Self {
        let mut k = master ^ 0x5851_F42D_4C95_7F2D;
        let a = splitmix64(&mut k);
        let mut j = index.wrapping_mul(0xD134_2543_DE82_EF95) ^ a;
        Rng::seed(splitmix64(&mut j))
    }

    /// The generator of error source `source` of sample `index` of a campaign seeded with
    /// `master` (issue 16 item 2): its own stream, so switching one source on or off, or
    /// changing its sigma, changes no other source's draws and none of the sample's own
    /// stream ([`Rng::for_sample`], which the Table 1 parameters keep drawing on). The key is
    /// the sample's key mixed once more with the source id through SplitMix64; source ids
    /// are fixed forever (`capture::sources::SourceId`).
    pub fn for_source(master: u64, index: u64, source: u64) -> Self {
        let mut k = master ^ 0x5851_F42D_4C95_7F2D;
        let a = splitmix64(&mut k);
        let mut j = index.wrapping_mul(0xD134_2543_DE82_EF95) ^ a;
        let b = splitmix64(&mut j);
        let mut m = b ^ source.wrapping_add(1).wrapping_mul(0x9FB2_1C65_1E98_DF25);
        Rng::seed(splitmix64(&mut m))
    }

    /// A standard normal deviate N(0, 1), by Marsaglia's polar method (Marsaglia & Bray
    /// 1964): exact in distribution, two uniforms per try, acceptance π/4. The second
    /// deviate of each pair is discarded so that a draw never depends on an earlier call's
    /// leftovers (a sample's numbers are then a pure function of its stream).
    pub fn normal(&mut self) -> f64 {
        loop {
            let u = 2.0 * self.uniform() - 1.0;
            let v = 2.0 * self.uniform() - 1.0;
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                return u * (-2.0 * libm::log(s) / s).sqrt();
            }
        }
    }

    /// Uniform integer in `0..n` (n > 0), unbiased (Lemire's multiply-and-reject).
    pub fn below(&mut self, n: u64) -> u64 {
        assert!(n > 0, "Rng::below(0)");
        loop {
            let m = (self.next_u64() as u128) * (n as u128);
            let low = m as u64;
            if low >= n.wrapping_neg() % n {
                return (m >> 64) as u64;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xoshiro_reference_stream() {
        // Reference: the authors' xoshiro256starstar.c with state {1, 2, 3, 4} gives
        // 11520, 0, 1509978240, 1215971899390074240 as its first outputs.
        let mut r = Rng { s: [1, 2, 3, 4] };
        assert_eq!(r.next_u64(), 11520);
        assert_eq!(r.next_u64(), 0);
        assert_eq!(r.next_u64(), 1509978240);
        assert_eq!(r.next_u64(), 1215971899390074240);
    }

    #[test]
    fn normal_has_unit_moments() {
        let mut r = Rng::seed(2007);
        let n = 200_000;
        let x: Vec<f64> = (0..n).map(|_| r.normal()).collect();
        let m = x.iter().sum::<f64>() / n as f64;
        let v = x.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / (n - 1) as f64;
        let k = x.iter().map(|a| (a - m).powi(4)).sum::<f64>() / n as f64 / (v * v);
        // Standard errors: mean 1/sqrt(n) = 2.2e-3, variance sqrt(2/n) = 3.2e-3,
        // kurtosis sqrt(24/n) = 1.1e-2; allow 5 of each.
        assert!(m.abs() < 0.011, "{m}");
        assert!((v - 1.0).abs() < 0.016, "{v}");
        assert!((k - 3.0).abs() < 0.055, "{k}");
        // P(|x| > 3) = 0.0027 for a normal; binomial sd sqrt(n p) / n = 1.2e-4.
        let tail = x.iter().filter(|a| a.abs() > 3.0).count() as f64 / n as f64;
        assert!((tail - 0.0027).abs() < 6e-4, "{tail}");
    }

    #[test]
    fn sample_streams_are_distinct_and_repeatable() {
        let a: Vec<u64> = (0..4).map(|i| Rng::for_sample(1, i).next_u64()).collect();
        let b: Vec<u64> = (0..4).map(|i| Rng::for_sample(1, i).next_u64()).collect();
        assert_eq!(a, b);
        let mut s = a.clone();
        s.sort();
        s.dedup();
        assert_eq!(s.len(), 4);
        assert_ne!(
            Rng::for_sample(1, 0).next_u64(),
            Rng::for_sample(2, 0).next_u64()
        );
    }

    #[test]
    fn below_is_uniform_enough() {
        let mut r = Rng::seed(7);
        let mut counts = [0u32; 3];
        for _ in 0..30_000 {
            counts[r.below(3) as usize] += 1;
        }
        // Binomial sd = sqrt(30000·(1/3)(2/3)) ≈ 82; allow 5 sd.
        for c in counts {
            assert!((c as i64 - 10_000).abs() < 410, "{counts:?}");
        }
    }
}
