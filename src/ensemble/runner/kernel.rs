//! The batch kernel: paths advanced in lockstep, their outputs recorded and reduced.

use std::ops::Range;

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::{Error, Result, RunError};
use crate::integrate::sde::{step_lanes_per_path, FixedSteps, Increment, Lanes, SdeScheme};
use crate::system::{State, StochasticSystem};

use super::super::path_rng;
use super::super::reduce::{PathOutputs, Reduction};
use super::{Ensemble, NonFinitePolicy, Partial, SavedPath, Source};
/// Observables at or beyond this magnitude (`2^512 ≈ 1.3e154`) are treated as non-finite:
/// their squares and products would overflow the exact sums.
const STATISTICS_BOUND: f64 = 1.340_780_792_994_259_7e154;

/// Steps per block of pre-drawn normals.
const BLOCK: usize = 32;

/// Fill the first `per_path` normals of each path's block from its own stream, in the
/// order of its draws: normal `j` of path `p` goes to row `j`, `normals[j * stride + p]`.
/// Kept out of line: inlined into the step loop's function it ran short of registers.
#[inline(never)]
fn draw_blocks(normals: &mut [f64], stride: usize, per_path: usize, rngs: &mut [ChaCha8Rng]) {
    let normals = &mut normals[..per_path * stride];
    for (p, rng) in rngs.iter_mut().enumerate() {
        for x in normals[p..].iter_mut().step_by(stride) {
            *x = StandardNormal.sample(rng);
        }
    }
}

/// One worker's buffers, reused from batch to batch.
pub(super) struct Scratch<const N: usize, const M: usize> {
    /// The batch's streams and path indices, in the order its paths run (grouped by
    /// switching times in a family batch).
    pub(super) rngs: Vec<ChaCha8Rng>,
    pub(super) indices: Vec<u64>,
    pub(super) lanes: Lanes<N, M>,
    pub(super) failed: Vec<Option<f64>>,
    pub(super) records: Vec<f64>,
    pub(super) save: Vec<bool>,
    pub(super) saved: Vec<Vec<State<N>>>,
}

impl<const N: usize, const M: usize> Default for Scratch<N, M> {
    fn default() -> Self {
        Self {
            rngs: Vec::new(),
            indices: Vec::new(),
            lanes: Lanes::default(),
            failed: Vec::new(),
            records: Vec::new(),
            save: Vec::new(),
            saved: Vec::new(),
        }
    }
}

/// The systems of a lockstep batch's paths.
pub(super) enum Systems<'s, S> {
    /// One system for every path: the scheme's lane kernels, which compute the time-only
    /// coefficients once per batch step.
    Shared(&'s S),
    /// One system per path (`[p]` for path `p`): each path stepped alone with its own
    /// system, exactly as in a batch of its own.
    PerPath(&'s [S]),
}

impl<'s, S> From<&'s [S]> for Systems<'s, S> {
    fn from(systems: &'s [S]) -> Self {
        Self::PerPath(systems)
    }
}

impl<'s, S> Systems<'s, S> {
    /// The system of path `p` of the batch.
    #[inline]
    fn get(&self, p: usize) -> &'s S {
        match *self {
            Self::Shared(system) => system,
            Self::PerPath(systems) => &systems[p],
        }
    }

    /// Advance every path of `lanes` from `t` to `t + h`.
    #[inline]
    fn step<Sch: SdeScheme, const N: usize, const M: usize>(
        &self,
        scheme: &Sch,
        t: f64,
        h: f64,
        lanes: &mut Lanes<N, M>,
    ) where
        S: StochasticSystem<N, M>,
    {
        match *self {
            Self::Shared(system) => scheme.step_lanes(system, t, h, lanes),
            Self::PerPath(systems) => step_lanes_per_path(scheme, systems, t, h, lanes),
        }
    }
}

impl<'a, S, Sch, const N: usize, const M: usize> Ensemble<'a, S, Sch, N, M>
where
    S: StochasticSystem<N, M> + Sync,
    Sch: SdeScheme + Send + Sync,
{
    /// Integrate paths `a..b` in lockstep and add them to `acc`.
    pub(super) fn run_batch<R: Reduction>(
        &self,
        a: u64,
        b: u64,
        n_obs: usize,
        acc: &mut Partial<N, R>,
        scratch: &mut Scratch<N, M>,
    ) -> Result<()> {
        let c = &self.config;
        scratch.rngs.clear();
        scratch.rngs.extend((a..b).map(|i| path_rng(c.seed, i)));
        scratch.indices.clear();
        scratch.indices.extend(a..b);
        match &self.source {
            Source::Shared(sys) => self.run_paths(
                Systems::Shared(*sys),
                0..(b - a) as usize,
                n_obs,
                scratch,
                acc,
            ),
            Source::Family(build) => self.run_family(build, n_obs, scratch, acc),
        }
    }

    /// Fold the finished paths with indices `indices` into `acc` (or record their failure).
    #[allow(clippy::too_many_arguments)]
    fn finish_paths<R: Reduction>(
        &self,
        indices: &[u64],
        n_obs: usize,
        failed: &[Option<f64>],
        records: &[f64],
        save: &[bool],
        saved: &mut [Vec<State<N>>],
        acc: &mut Partial<N, R>,
    ) {
        let c = &self.config;
        let (n, nt) = (failed.len(), c.grid.len());
        for (p, &index) in indices.iter().enumerate().take(n) {
            let record = &records[p * nt * n_obs..(p + 1) * nt * n_obs];
            // a non-finite state, or an observable at some output time that is non-finite
            // or so large that its products in the exact sums would overflow
            let bad_output = record
                .chunks_exact(n_obs)
                .position(|row| !row.iter().all(|v| v.abs() < STATISTICS_BOUND));
            if failed[p].is_some() || bad_output.is_some() {
                let time = failed[p].unwrap_or_else(|| c.grid[bad_output.unwrap_or(nt - 1)]);
                match c.policy {
                    NonFinitePolicy::Stop => {
                        acc.failure = match acc.failure {
                            Some(f) if f.0 < index => Some(f),
                            _ => Some((index, time)),
                        };
                    }
                    NonFinitePolicy::Exclude => acc.excluded += 1,
                }
                continue;
            }
            acc.reduction.push_path(&PathOutputs {
                index,
                times: &c.grid,
                observables: n_obs,
                values: record,
            });
            if save[p] {
                acc.saved.push(SavedPath {
                    index,
                    states: core::mem::take(&mut saved[p]),
                });
            }
        }
    }

    /// Integrate the paths `range` of `scratch` in lockstep, path `p` of the range with
    /// the system `systems.get(p)` (whose step times are all those of the first), and add
    /// them to `acc`.
    pub(super) fn run_paths<'s, R: Reduction>(
        &self,
        systems: impl Into<Systems<'s, S>>,
        range: Range<usize>,
        n_obs: usize,
        scratch: &mut Scratch<N, M>,
        acc: &mut Partial<N, R>,
    ) -> Result<()>
    where
        S: 's,
    {
        let systems = systems.into();
        let c = &self.config;
        let n = range.len();
        let nt = c.grid.len();
        let Scratch {
            rngs,
            indices,
            lanes,
            failed,
            records,
            save,
            saved,
        } = scratch;
        let (rngs, indices) = (&mut rngs[range.clone()], &indices[range]);
        // Normals are drawn per path in blocks of BLOCK steps, in the order
        // `Increment::sample` would draw them, so the numbers match a single-path run.
        let per_step = Increment::<M>::normals_per_step(Sch::NEEDS_I10);
        let per_path = BLOCK * per_step;
        lanes.reset(n, per_path);
        failed.clear();
        failed.resize(n, None);
        for (p, rng) in rngs.iter_mut().enumerate() {
            let x = match (&self.sampler, self.initial) {
                (Some(f), _) => f(rng),
                (None, Some(x0)) => x0,
                (None, None) => State::<N>::zeros(),
            };
            if !x.iter().all(|v| v.is_finite()) {
                failed[p] = Some(c.t0);
            }
            lanes.set_state(p, &x);
        }
        records.clear();
        records.resize(n * nt * n_obs, 0.0);
        save.clear();
        save.extend(indices.iter().map(|&i| self.wants_saved(i)));
        saved.clear();
        saved.extend(save.iter().map(|&s| {
            if s {
                Vec::with_capacity(nt)
            } else {
                Vec::new()
            }
        }));
        let sys_obs = S::OBSERVABLES.len();
        let mut used = BLOCK;
        let sys = systems.get(0);
        let mut clock = FixedSteps::new(sys, c.t0, c.step, c.grid[nt - 1]);
        let mut steps = 0usize;
        for (g, &target) in c.grid.iter().enumerate() {
            while let Some((t, h, _)) = clock.next(sys, target)? {
                steps += 1;
                if steps > c.max_steps {
                    return Err(Error::Run(RunError::TooManySteps {
                        time: t,
                        max_steps: c.max_steps,
                    }));
                }
                if used == BLOCK {
                    let (normals, stride) = lanes.normals_mut();
                    draw_blocks(normals, stride, per_path, rngs);
                    used = 0;
                }
                lanes.set_row(used * per_step);
                systems.step(&self.scheme, t, h, lanes);
                used += 1;
                // one branch per batch step
                if !lanes.all_finite() {
                    for (p, f) in failed.iter_mut().enumerate() {
                        if f.is_none() && !lanes.state(p).iter().all(|v| v.is_finite()) {
                            *f = Some(clock.t);
                        }
                    }
                }
            }
            for p in 0..n {
                let x = &lanes.state(p);
                let row = &mut records[(p * nt + g) * n_obs..(p * nt + g + 1) * n_obs];
                systems.get(p).observe(target, x, &mut row[..sys_obs]);
                for (k, (_, f)) in self.observers.iter().enumerate() {
                    row[sys_obs + k] = f(target, x);
                }
                if save[p] {
                    saved[p].push(*x);
                }
            }
        }
        self.finish_paths(indices, n_obs, failed, records, save, saved, acc);
        Ok(())
    }
}
