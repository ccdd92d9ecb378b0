//! Seeded noise for simulated sensors: the same seed gives the same samples on every machine
//! and in the browser, so a figure with noise redraws identically and a test can assert on it.
//!
//! Gaussian samples come from the Box–Muller transform of uniform samples of a xorshift
//! generator (`rand_xorshift`); the transform is four lines, so it is written here rather than
//! adding `rand_distr` for it.

use rand_core::{Rng, SeedableRng};
use rand_xorshift::XorShiftRng;

/// A seeded source of uniform and Gaussian samples.
#[derive(Debug, Clone)]
pub struct Noise {
    rng: XorShiftRng,
    spare: Option<f64>,
}

impl Noise {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Noise {
        Noise { rng: XorShiftRng::seed_from_u64(seed), spare: None }
    }

    /// A uniform sample in (0, 1].
    pub fn uniform(&mut self) -> f64 {
        // 53 random bits, shifted off zero.
        ((self.rng.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// A Gaussian sample with mean 0 and standard deviation `sd`.
    pub fn gaussian(&mut self, sd: f64) -> f64 {
        let z = match self.spare.take() {
            Some(z) => z,
            None => {
                let (u1, u2) = (self.uniform(), self.uniform());
                let r = (-2.0 * u1.ln()).sqrt();
                let a = std::f64::consts::TAU * u2;
                self.spare = Some(r * a.sin());
                r * a.cos()
            }
        };
        sd * z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_samples_have_the_asked_spread_and_repeat_with_the_seed() {
        let mut n = Noise::new(7);
        let xs: Vec<f64> = (0..200_000).map(|_| n.gaussian(0.5)).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        // Standard errors: 0.5/√N ≈ 0.0011 for the mean, ≈ 0.3 % for the variance.
        assert!(mean.abs() < 0.005, "{mean}");
        assert!((var / 0.25 - 1.0).abs() < 0.015, "{var}");
        let mut m = Noise::new(7);
        assert!(xs.iter().take(10).all(|&x| x == m.gaussian(0.5)));
        assert_ne!(Noise::new(8).gaussian(1.0), Noise::new(7).gaussian(1.0));
    }
}
