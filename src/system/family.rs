use rand::Rng;

use crate::error::Result;

/// A family of systems with random parameters: each path draws its own parameters once,
/// from its own RNG stream, and gets its own system (the "statistical model" of internal
/// factors, Sections 1.1.5 and 1.2.2).
///
/// ```
/// use geardyn::excitation::{Constant, RandomParameter};
/// use geardyn::mesh::{Backlash, ContactDamping, Friction, FrictionFactors, SquareWave};
/// use geardyn::system::{Family, FrictionPair, KinematicPinion, SystemFamily};
/// use rand::SeedableRng;
///
/// // a Chapter 2 friction pair with friction coefficient μ
/// let pair = |mu: f64| -> geardyn::Result<_> {
///     let phi_n = core::f64::consts::TAU / 20.0;
///     Ok(FrictionPair::new(
///         SquareWave::from_contact_ratio(1.6e8, 0.9e8, phi_n, 1.6)?,
///         ContactDamping::new(1.32e5)?,
///         Friction::new(mu, FrictionFactors::new(8.3, 17.7, 19.1)?, phi_n)?,
///         Backlash::new(5.0e-5)?,
///         KinematicPinion::new(0.0, 125.8)?,
///         Constant::new(2.0e4)?,
///     ))
/// };
/// let mu = RandomParameter::uniform(0.02, 0.08)?;
/// let family = Family::new(move |rng: &mut dyn rand::Rng| pair(mu.sample(rng)));
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let pair = family.sample(&mut rng)?;
/// assert!((0.02..0.08).contains(&pair.friction().coefficient()));
/// # Ok::<(), geardyn::Error>(())
/// ```
pub trait SystemFamily {
    /// The system each path gets.
    type System;
    /// Draw one member.
    fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Result<Self::System>;
}

/// A [`SystemFamily`] given by a closure that builds a system from an RNG.
pub struct Family<F> {
    build: F,
}

impl<F> core::fmt::Debug for Family<F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Family").finish_non_exhaustive()
    }
}

impl<F> Family<F> {
    /// The family built by `build`.
    pub fn new(build: F) -> Self {
        Self { build }
    }
}

impl<S, F: Fn(&mut dyn rand::Rng) -> Result<S>> SystemFamily for Family<F> {
    type System = S;
    fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Result<S> {
        let mut adapter = Adapter(rng);
        (self.build)(&mut adapter)
    }
}

/// Presents any `R: Rng + ?Sized` as a sized `Rng` so it can be passed as `&mut dyn Rng`.
struct Adapter<'a, R: ?Sized>(&'a mut R);

impl<R: Rng + ?Sized> rand::TryRng for Adapter<'_, R> {
    type Error = core::convert::Infallible;
    fn try_next_u32(&mut self) -> core::result::Result<u32, Self::Error> {
        Ok(self.0.next_u32())
    }
    fn try_next_u64(&mut self) -> core::result::Result<u64, Self::Error> {
        Ok(self.0.next_u64())
    }
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> core::result::Result<(), Self::Error> {
        self.0.fill_bytes(dst);
        Ok(())
    }
}
