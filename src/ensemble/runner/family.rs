//! Family runs: members drawn per path, grouped by their discontinuity schedules.

use std::ops::Range;

use crate::error::Result;
use crate::integrate::sde::SdeScheme;
use crate::system::StochasticSystem;

use super::super::reduce::Reduction;
use super::{Builder, Ensemble, Partial, Scratch};
/// `v` reordered so that its `k`-th element is the `order[k]`-th of `v` (`order` is a
/// permutation).
fn permute<T>(v: Vec<T>, order: &[usize]) -> Vec<T> {
    let mut slots: Vec<Option<T>> = v.into_iter().map(Some).collect();
    order
        .iter()
        .map(|&p| {
            slots[p]
                .take()
                .expect("a permutation takes each element once")
        })
        .collect()
}

impl<'a, S, Sch, const N: usize, const M: usize> Ensemble<'a, S, Sch, N, M>
where
    S: StochasticSystem<N, M> + Sync,
    Sch: SdeScheme + Send + Sync,
{
    /// Integrate the paths of `scratch` (a batch), each with its own member of the family
    /// drawn from its own stream, in path order, and checked by the scheme. The members
    /// are grouped by their switching times ([`Ensemble::group`]) and each group runs in
    /// lockstep. When a member cannot be drawn (or is refused), the paths before it run
    /// first, so that the error reported is that of the lowest failing path, as when each
    /// path is a batch of its own.
    pub(super) fn run_family<R: Reduction>(
        &self,
        build: &Builder<'a, S>,
        n_obs: usize,
        scratch: &mut Scratch<N, M>,
        acc: &mut Partial<N, R>,
    ) -> Result<()> {
        let mut members = Vec::with_capacity(scratch.rngs.len());
        let mut failure = None;
        for rng in scratch.rngs.iter_mut() {
            match build(rng).and_then(|m| self.scheme.check(&m).map(|()| m)) {
                Ok(m) => members.push(m),
                Err(e) => {
                    failure = Some(e);
                    break;
                }
            }
        }
        scratch.rngs.truncate(members.len());
        scratch.indices.truncate(members.len());
        let (members, groups) = self.group(members, scratch);
        for range in groups {
            self.run_paths(&members[range.clone()], range, n_obs, scratch, acc)?;
        }
        failure.map_or(Ok(()), Err)
    }

    /// Group a family batch's members by their discontinuity schedules
    /// ([`Ensemble::schedule`]): members whose schedules are equal bit for bit step through
    /// the same times and share a lockstep batch (a hash of each schedule finds the
    /// candidates, a walk of both confirms). The members, and the streams and indices of
    /// `scratch`, are reordered so that each group is contiguous, groups in the order of
    /// their first member and paths in their order within a group; the groups' ranges.
    fn group(&self, members: Vec<S>, scratch: &mut Scratch<N, M>) -> (Vec<S>, Vec<Range<usize>>) {
        use std::hash::{DefaultHasher, Hash, Hasher};
        let n = members.len();
        // a schedule longer than the step budget is compared with none
        let keys: Vec<Option<u64>> = members
            .iter()
            .map(|m| {
                let mut h = DefaultHasher::new();
                let len = self.schedule(m).inspect(|d| d.hash(&mut h)).count();
                (len < self.schedule_cap()).then(|| h.finish())
            })
            .collect();
        let mut firsts: Vec<usize> = Vec::new();
        let mut ids = Vec::with_capacity(n);
        for p in 0..n {
            let same = |&q: &usize| {
                keys[p].is_some()
                    && keys[q] == keys[p]
                    && self.schedule(&members[q]).eq(self.schedule(&members[p]))
            };
            ids.push(firsts.iter().position(same).unwrap_or_else(|| {
                firsts.push(p);
                firsts.len() - 1
            }));
        }
        let mut members = members;
        if !ids.is_sorted() {
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by_key(|&p| ids[p]);
            members = permute(members, &order);
            scratch.rngs = permute(core::mem::take(&mut scratch.rngs), &order);
            scratch.indices = permute(core::mem::take(&mut scratch.indices), &order);
            ids.sort_unstable();
        }
        let mut groups = Vec::with_capacity(firsts.len());
        let mut from = 0;
        for p in 1..=n {
            if p == n || ids[p] != ids[from] {
                groups.push(from..p);
                from = p;
            }
        }
        (members, groups)
    }

    /// What decides the step times of a path of `sys` (its steps land on the system's
    /// discontinuities): the answers of
    /// [`System::next_discontinuity`](crate::system::System::next_discontinuity), as bits,
    /// just before `t0`, at every output time (where a step may land next to a
    /// discontinuity), and at `t0` and along the chain of discontinuities that follows, up
    /// to the first beyond `t_end + step` (one more than the step budget at most). Under
    /// its contract (the first discontinuity strictly after `t`) the answers anywhere on
    /// the span follow from these, so members with equal schedules step through the same
    /// times. Computed as it is read: no memory, one call per item.
    fn schedule<'s>(&'s self, sys: &'s S) -> impl Iterator<Item = Option<u64>> + 's {
        let c = &self.config;
        let limit = c.grid[c.grid.len() - 1] + c.step;
        let at = move |t: f64| sys.next_discontinuity(t);
        let probes = core::iter::once(c.t0.next_down()).chain(c.grid.iter().copied());
        let chain = core::iter::successors(Some((c.t0, at(c.t0))), move |&(t, d)| match d {
            Some(d) if d > t && d <= limit => Some((d, at(d))),
            _ => None,
        });
        probes
            .map(at)
            .chain(chain.map(|(_, d)| d))
            .map(|d| d.map(f64::to_bits))
            .take(self.schedule_cap())
    }

    /// The most items of a [`Ensemble::schedule`]: one probe before `t0`, one per output
    /// time, and a chain of one more than the step budget; a schedule that reaches it is
    /// compared with none.
    fn schedule_cap(&self) -> usize {
        let c = &self.config;
        c.max_steps.saturating_add(c.grid.len() + 2)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Ensemble, EnsembleConfig, Scratch};
    use crate::ensemble::path_rng;
    use crate::excitation::Constant;
    use crate::integrate::sde::Sra1;
    use crate::mesh::{Backlash, SquareWave, ViscousDamping};
    use crate::system::WenYang;

    /// A family batch's members are grouped by their switching times, not their other
    /// parameters: groups in the order of their first member, paths in order within a
    /// group, each stream and index moved with its member.
    #[test]
    fn family_members_are_grouped_by_their_switching_times() {
        let member = |period: f64, damping: f64| {
            WenYang::new(
                SquareWave::new(2.0, 1.0, period, 0.5).unwrap(),
                ViscousDamping::new(damping).unwrap(),
                Backlash::new(0.0).unwrap(),
                Constant::new(1.0).unwrap(),
            )
        };
        // (period, damping) of paths 10..17; 20 and 40 first switch beyond the span
        // (t_end = 3), at different times
        let params = [
            (1.0, 1.0),
            (1.25, 1.0),
            (1.0, 2.0),
            (20.0, 1.0),
            (1.25, 3.0),
            (1.0, 1.0),
            (40.0, 1.0),
        ];
        let members: Vec<_> = params.iter().map(|&(p, c)| member(p, c)).collect();
        let config = EnsembleConfig::new(7, 0.0, &[1.0, 3.0], 0.01).unwrap();
        let first = member(1.0, 1.0);
        let ensemble = Ensemble::new(&first, Sra1, config);
        let mut scratch = Scratch::<2, 1> {
            indices: (10..17).collect(),
            rngs: (10..17).map(|i| path_rng(0, i)).collect(),
            ..Scratch::default()
        };
        let (members, groups) = ensemble.group(members, &mut scratch);
        assert_eq!(groups, vec![0..3, 3..5, 5..6, 6..7]);
        assert_eq!(scratch.indices, vec![10, 12, 15, 11, 14, 13, 16]);
        for (k, &i) in scratch.indices.iter().enumerate() {
            assert_eq!(scratch.rngs[k], path_rng(0, i));
            let (period, damping) = params[(i - 10) as usize];
            assert_eq!(
                format!("{:?}", members[k]),
                format!("{:?}", member(period, damping))
            );
        }
        // already in order: nothing moves
        let members: Vec<_> = [1.0, 1.0, 2.0].iter().map(|&p| member(p, 1.0)).collect();
        scratch.indices = vec![0, 1, 2];
        let (_, groups) = ensemble.group(members, &mut scratch);
        assert_eq!(groups, vec![0..2, 2..3]);
        assert_eq!(scratch.indices, vec![0, 1, 2]);
        // more discontinuities on the span than the step budget: compared with none
        let config = EnsembleConfig::new(2, 0.0, &[1.0, 3.0], 0.01).unwrap();
        let ensemble = Ensemble::new(&first, Sra1, config.max_steps(4).unwrap());
        let members: Vec<_> = [1.0, 1.0].iter().map(|&p| member(p, 1.0)).collect();
        let (_, groups) = ensemble.group(members, &mut scratch);
        assert_eq!(groups, vec![0..1, 1..2]);
    }
}
