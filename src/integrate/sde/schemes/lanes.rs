//! The state views the schemes' updates run on: a batch of paths as lanes (one lane per
//! state component, the paths along it), either the ensemble's structure of arrays
//! ([`Lanes`], every path of the batch at once, loops over the paths that the compiler
//! vectorises) or the states of a slice one path at a time ([`Batch`], lanes of length
//! one). Each scheme's update is written once against [`Regs`], so a single path, a slice
//! of states and the ensemble's lanes run the same operations in the same order and agree
//! bit for bit (the unit tests below check it for every scheme).

use core::marker::PhantomData;

use nalgebra::{SMatrix, SVector};

use super::SdeScheme;
use crate::integrate::sde::Increment;
use crate::system::{State, StochasticSystem, System};

/// `1/√3` (as in [`Increment`]).
const INV_SQRT_3: f64 = 0.577_350_269_189_625_8;

/// `f64`s per cache line.
const LINE: usize = 8;

/// Scratch lanes a kernel may use: `4N + M` (SRA3 needs `k1, k2, k3` and a stage, and
/// `χ`).
const fn scratch_lanes(n: usize, m: usize) -> usize {
    4 * n + m
}

/// The ensemble's batch of paths in lanes (structure of arrays: one contiguous lane per
/// state component, the paths along it), with the block of standard normals they draw.
///
/// Only the ensemble builds and fills it; a scheme advances it with
/// [`SdeScheme::step_lanes`], whose default steps each path through
/// [`SdeScheme::step_batch`].
#[derive(Debug, Clone, Default)]
pub struct Lanes<const N: usize, const M: usize> {
    /// Paths in the batch.
    n: usize,
    /// Distance between consecutive lanes (an odd number of cache lines, so that the
    /// lanes do not all fall into the same few L1 sets).
    stride: usize,
    /// The states: lane `i` is `x[i * stride..][..n]`.
    x: Vec<f64>,
    /// Scratch lanes.
    tmp: Vec<f64>,
    /// Row `j` (`normals[j * stride..][..n]`) holds the `j`-th normal of the block of
    /// every path.
    normals: Vec<f64>,
    /// The first row of the current step.
    row: usize,
    /// The gathered paths' states and increments.
    states: Vec<State<N>>,
    increments: Vec<Increment<M>>,
    z: Vec<f64>,
}
impl<const N: usize, const M: usize> Lanes<N, M> {
    /// Make room for `n` paths and `rows` normals per path (the contents are unspecified).
    pub(crate) fn reset(&mut self, n: usize, rows: usize) {
        self.n = n;
        self.stride = (n.div_ceil(LINE) | 1) * LINE;
        self.x.clear();
        self.x.resize(N * self.stride, 0.0);
        self.tmp.clear();
        self.tmp.resize(scratch_lanes(N, M) * self.stride, 0.0);
        self.normals.clear();
        self.normals.resize(rows * self.stride, 0.0);
        self.row = 0;
    }

    /// The state of path `p`.
    #[inline]
    pub(crate) fn state(&self, p: usize) -> State<N> {
        State::<N>::from_fn(|i, _| self.x[i * self.stride + p])
    }

    /// Set the state of path `p`.
    #[inline]
    pub(crate) fn set_state(&mut self, p: usize, x: &State<N>) {
        for (i, v) in x.iter().enumerate() {
            self.x[i * self.stride + p] = *v;
        }
    }

    /// The rows of normals and their stride: normal `j` of path `p` goes to
    /// `rows[j * stride + p]`.
    pub(crate) fn normals_mut(&mut self) -> (&mut [f64], usize) {
        (&mut self.normals, self.stride)
    }

    /// The next step reads its normals from row `row` on.
    pub(crate) fn set_row(&mut self, row: usize) {
        self.row = row;
    }

    /// Whether every component of every state is finite: `v − v` is `+0` (all bits
    /// zero) exactly for a finite `v`, so one OR of bits per component, no branch.
    pub(crate) fn all_finite(&self) -> bool {
        let mut bad = 0u64;
        for lane in self.x.chunks_exact(self.stride) {
            #[allow(clippy::eq_op)] // v − v is the point: NaN exactly when v is not finite
            for v in &lane[..self.n] {
                bad |= (v - v).to_bits();
            }
        }
        bad == 0
    }
}

/// `K` lanes of length `n`, `stride` apart, from the start of `buf`.
#[inline]
fn view<const K: usize>(buf: &[f64], stride: usize, n: usize) -> [&[f64]; K] {
    core::array::from_fn(|i| &buf[i * stride..i * stride + n])
}

/// `K` mutable lanes of length `n`, `stride` apart, from the start of `buf`.
#[inline]
fn view_mut<const K: usize>(buf: &mut [f64], stride: usize, n: usize) -> [&mut [f64]; K] {
    let mut lanes = buf.chunks_mut(stride).map(|lane| &mut lane[..n]);
    core::array::from_fn(|_| lanes.next().expect("the buffer holds K lanes"))
}

/// Row `i` of `b`.
#[inline]
pub(super) fn row<const N: usize, const M: usize>(b: &SMatrix<f64, N, M>, i: usize) -> [f64; M] {
    core::array::from_fn(|k| b[(i, k)])
}

/// `(B v)_i` for path `p`, summed as nalgebra's matrix–vector product sums it (column by
/// column), so that it equals `(b * v)[i]` bit for bit.
#[inline(always)]
pub(super) fn dot<const M: usize>(row: &[f64; M], v: &[&[f64]; M], p: usize) -> f64 {
    if M == 0 {
        return 0.0;
    }
    let mut s = row[0] * v[0][p];
    for k in 1..M {
        s += row[k] * v[k][p];
    }
    s
}

/// `(B ΔW)_i` for path `p` with `ΔW_k = √h z_k`, summed as nalgebra's matrix–vector
/// product sums it (column by column), so that it equals `(b * dw)[i]` bit for bit.
#[inline(always)]
pub(super) fn dot_scaled<const M: usize>(
    row: &[f64; M],
    sh: f64,
    z: &[&[f64]; M],
    p: usize,
) -> f64 {
    if M == 0 {
        return 0.0;
    }
    let mut s = row[0] * (sh * z[0][p]);
    for k in 1..M {
        s += row[k] * (sh * z[k][p]);
    }
    s
}

/// `χ = I_(1,0)/h` of every path, lane by lane, from the rows of normals that start at
/// `row` (`ξ1[k]`, `ξ2[k]` in rows `row + 2k`, `row + 2k + 1`), formed exactly as
/// [`Increment::from_standard`] forms `I_(1,0)`.
#[inline]
fn chi_lanes<const M: usize>(
    h: f64,
    normals: &[f64],
    row: usize,
    stride: usize,
    n: usize,
    chi: &mut [f64],
) {
    let half = 0.5 * h * h.sqrt();
    let inv_h = 1.0 / h;
    for (k, lane) in chi.chunks_mut(stride).take(M).enumerate() {
        let z1 = &normals[(row + 2 * k) * stride..][..n];
        let z2 = &normals[(row + 2 * k + 1) * stride..][..n];
        for ((c, a), b) in lane[..n].iter_mut().zip(z1).zip(z2) {
            *c = half * (a + b * INV_SQRT_3) * inv_h;
        }
    }
}

/// Any scheme, any noise: each path gathered into a [`State`] with its [`Increment`],
/// stepped by [`SdeScheme::step_batch`] and scattered back.
pub(crate) fn generic<Sch, S, const N: usize, const M: usize>(
    scheme: &Sch,
    system: &S,
    t: f64,
    h: f64,
    l: &mut Lanes<N, M>,
) where
    Sch: SdeScheme,
    S: StochasticSystem<N, M>,
{
    gathered::<Sch, N, M>(h, l, |states, increments| {
        scheme.step_batch(system, t, h, states, increments);
    });
}

/// Each path with its own system (`systems[p]` for path `p`, one per path): gathered as
/// by [`generic`] and stepped alone by [`SdeScheme::step_batch`], so that it computes
/// exactly what a batch of that path alone computes.
pub(crate) fn per_path<Sch, S, const N: usize, const M: usize>(
    scheme: &Sch,
    systems: &[S],
    t: f64,
    h: f64,
    l: &mut Lanes<N, M>,
) where
    Sch: SdeScheme,
    S: StochasticSystem<N, M>,
{
    debug_assert_eq!(systems.len(), l.n);
    gathered::<Sch, N, M>(h, l, |states, increments| {
        let paths = states.iter_mut().zip(increments);
        for (system, (x, dw)) in systems.iter().zip(paths) {
            let (x, dw) = (core::slice::from_mut(x), core::slice::from_ref(dw));
            scheme.step_batch(system, t, h, x, dw);
        }
    });
}

/// Gather every path into a [`State`] with its [`Increment`] over a step `h`, let `step`
/// advance them, and scatter them back.
#[inline]
fn gathered<Sch, const N: usize, const M: usize>(
    h: f64,
    l: &mut Lanes<N, M>,
    step: impl FnOnce(&mut [State<N>], &[Increment<M>]),
) where
    Sch: SdeScheme,
{
    let per = Increment::<M>::normals_per_step(Sch::NEEDS_I10);
    let mut states = core::mem::take(&mut l.states);
    let mut increments = core::mem::take(&mut l.increments);
    let mut z = core::mem::take(&mut l.z);
    states.clear();
    increments.clear();
    z.clear();
    z.resize(per, 0.0);
    for p in 0..l.n {
        states.push(l.state(p));
        for (j, v) in z.iter_mut().enumerate() {
            *v = l.normals[(l.row + j) * l.stride + p];
        }
        increments.push(Increment::from_standard_unchecked(h, Sch::NEEDS_I10, &z));
    }
    step(&mut states, &increments);
    for (p, x) in states.iter().enumerate() {
        l.set_state(p, x);
    }
    l.states = states;
    l.increments = increments;
    l.z = z;
}

/// How a view evaluates the drift of a batch: `x` and `out` hold `N` lanes of `n` paths,
/// `stride` apart.
pub(crate) trait Layout {
    /// `out ← a(t, x)` for every path, given `c = system.coeffs(t)`.
    fn drift<S: System<N>, const N: usize>(
        system: &S,
        t: f64,
        c: &S::Coeffs,
        x: &[f64],
        out: &mut [f64],
        n: usize,
        stride: usize,
    );
}

/// One path whose lanes are the components of a [`State`] (`n = 1`, stride 1): the drift
/// by [`System::drift`].
pub(crate) enum OnePath {}

impl Layout for OnePath {
    #[inline(always)]
    fn drift<S: System<N>, const N: usize>(
        system: &S,
        t: f64,
        c: &S::Coeffs,
        x: &[f64],
        out: &mut [f64],
        _n: usize,
        _stride: usize,
    ) {
        let x = State::<N>::from_column_slice(&x[..N]);
        let mut a = State::<N>::zeros();
        system.drift(t, c, &x, &mut a);
        out[..N].copy_from_slice(a.as_slice());
    }
}

/// The ensemble's lanes: the drift by [`System::drift_lanes`], once for the whole batch.
pub(crate) enum Soa {}

impl Layout for Soa {
    #[inline(always)]
    fn drift<S: System<N>, const N: usize>(
        system: &S,
        t: f64,
        c: &S::Coeffs,
        x: &[f64],
        out: &mut [f64],
        n: usize,
        stride: usize,
    ) {
        system.drift_lanes(t, c, view(x, stride, n), view_mut(out, stride, n));
    }
}

/// The lanes a scheme's update reads and writes: lane `i` of a register `r` is
/// `r[i * stride..][..n]`.
pub(crate) struct Regs<'a, L, const N: usize, const M: usize> {
    /// Paths in the lanes.
    pub(crate) n: usize,
    /// Distance between consecutive lanes of a register.
    pub(crate) stride: usize,
    /// The states (`N` lanes), advanced in place.
    pub(crate) x: &'a mut [f64],
    /// Scratch registers, `N` lanes each.
    pub(crate) k1: &'a mut [f64],
    pub(crate) k2: &'a mut [f64],
    pub(crate) k3: &'a mut [f64],
    pub(crate) stage: &'a mut [f64],
    /// `χ = I_(1,0)/h` per channel (formed only for schemes with [`SdeScheme::NEEDS_I10`]).
    pub(crate) chi: [&'a [f64]; M],
    /// `ΔW = sh · z` per channel.
    pub(crate) z: [&'a [f64]; M],
    pub(crate) sh: f64,
    layout: PhantomData<L>,
}

/// A batch of paths seen as lanes: what a scheme's update runs on.
pub(crate) trait Paths<const N: usize, const M: usize> {
    /// How the drift of the lanes is evaluated.
    type Layout: Layout;
    /// Run `update` over every path for a step `h`: on all the lanes at once, or path by
    /// path. `with_i10` as [`SdeScheme::NEEDS_I10`] (then `χ` is formed).
    fn each(&mut self, h: f64, with_i10: bool, update: impl FnMut(Regs<'_, Self::Layout, N, M>));
}

/// A slice of states with their increments, path `i` driven by `increments[i]`.
pub(crate) struct Batch<'a, const N: usize, const M: usize> {
    pub(crate) xs: &'a mut [State<N>],
    pub(crate) increments: &'a [Increment<M>],
}

/// The entries of `v` as `M` lanes of one path.
#[inline(always)]
fn lanes_of<const M: usize>(v: &SVector<f64, M>) -> [&[f64]; M] {
    core::array::from_fn(|k| &v.as_slice()[k..k + 1])
}

impl<const N: usize, const M: usize> Paths<N, M> for Batch<'_, N, M> {
    type Layout = OnePath;

    #[inline(always)]
    fn each(&mut self, h: f64, with_i10: bool, mut update: impl FnMut(Regs<'_, OnePath, N, M>)) {
        debug_assert_eq!(self.xs.len(), self.increments.len());
        let inv_h = 1.0 / h;
        let (mut k1, mut k2) = (State::<N>::zeros(), State::<N>::zeros());
        let (mut k3, mut stage) = (State::<N>::zeros(), State::<N>::zeros());
        for (x, inc) in self.xs.iter_mut().zip(self.increments) {
            let chi: SVector<f64, M> = if with_i10 {
                inc.i10 * inv_h
            } else {
                SVector::zeros()
            };
            update(Regs {
                n: 1,
                stride: 1,
                x: x.as_mut_slice(),
                k1: k1.as_mut_slice(),
                k2: k2.as_mut_slice(),
                k3: k3.as_mut_slice(),
                stage: stage.as_mut_slice(),
                chi: lanes_of(&chi),
                z: lanes_of(&inc.dw),
                sh: 1.0,
                layout: PhantomData,
            });
        }
    }
}

impl<const N: usize, const M: usize> Paths<N, M> for Lanes<N, M> {
    type Layout = Soa;

    /// The states, the standard normals `ξ1[k]` of the current step as `M` lanes (`ΔW =
    /// √h ξ1` formed in the loops, exactly as [`Increment::from_standard`] forms it), and
    /// the scratch lanes, with `χ` formed when `with_i10`.
    #[inline(always)]
    fn each(&mut self, h: f64, with_i10: bool, mut update: impl FnMut(Regs<'_, Soa, N, M>)) {
        let (s, n, row) = (self.stride, self.n, self.row);
        let (k1, rest) = self.tmp.split_at_mut(N * s);
        let (k2, rest) = rest.split_at_mut(N * s);
        let (k3, rest) = rest.split_at_mut(N * s);
        let (stage, rest) = rest.split_at_mut(N * s);
        let chi = &mut rest[..M * s];
        let per = if with_i10 { 2 } else { 1 };
        if with_i10 {
            chi_lanes::<M>(h, &self.normals, row, s, n, chi);
        }
        update(Regs {
            n,
            stride: s,
            x: &mut self.x,
            k1,
            k2,
            k3,
            stage,
            chi: view::<M>(chi, s, n),
            z: view::<M>(&self.normals[row * s..], per * s, n),
            sh: h.sqrt(),
            layout: PhantomData,
        });
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::SMatrix;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};

    use super::Lanes;
    use crate::integrate::sde::{
        EulerMaruyama, Increment, Milstein, SdeScheme, Sra1, Sra3, StochasticHeun, SymplecticEuler,
    };
    use crate::system::{Calculus, NoiseKind, State, StochasticSystem, System};

    /// A two-channel system whose noise is additive or, with `gain != 0`, multiplicative.
    #[derive(Debug)]
    struct Probe {
        gain: f64,
        calculus: Calculus,
    }

    impl System<2> for Probe {
        type Coeffs = f64;
        const OBSERVABLES: &'static [&'static str] = &["x", "v"];
        fn coeffs(&self, t: f64) -> f64 {
            1.0 + 0.3 * (7.0 * t).cos()
        }
        fn drift(&self, _t: f64, c: &f64, x: &State<2>, out: &mut State<2>) {
            out[0] = x[1];
            out[1] = -c * x[0].sin() - 0.2 * x[1] + 0.1;
        }
        fn observe(&self, _t: f64, x: &State<2>, out: &mut [f64]) {
            out.copy_from_slice(x.as_slice());
        }
    }

    impl StochasticSystem<2, 2> for Probe {
        fn noise_kind(&self) -> NoiseKind {
            if self.gain == 0.0 {
                NoiseKind::Additive
            } else {
                NoiseKind::Multiplicative(self.calculus)
            }
        }
        fn diffusion(&self, _t: f64, c: &f64, x: &State<2>, out: &mut SMatrix<f64, 2, 2>) {
            out[(0, 0)] = 0.01;
            out[(1, 0)] = 0.3 * c + self.gain * x[1];
            out[(0, 1)] = -0.02;
            out[(1, 1)] = 0.1 + self.gain * x[0];
        }
    }

    /// `n` random states in lanes with three steps of random normals (the current step
    /// the second), and the increments of the current step.
    fn filled<Sch: SdeScheme>(
        n: usize,
        h: f64,
        rng: &mut rand_chacha::ChaCha8Rng,
    ) -> (Vec<State<2>>, Vec<Increment<2>>, Lanes<2, 2>) {
        let per = Increment::<2>::normals_per_step(Sch::NEEDS_I10);
        let rows = 3 * per;
        let start: Vec<State<2>> = (0..n)
            .map(|_| {
                State::<2>::from_fn(|_, _| 0.4 * Distribution::<f64>::sample(&StandardNormal, rng))
            })
            .collect();
        let mut lanes = Lanes::<2, 2>::default();
        lanes.reset(n, rows);
        for (p, x) in start.iter().enumerate() {
            lanes.set_state(p, x);
        }
        let (normals, stride) = lanes.normals_mut();
        let z: Vec<Vec<f64>> = (0..n)
            .map(|_| (0..rows).map(|_| StandardNormal.sample(rng)).collect())
            .collect();
        for (p, zs) in z.iter().enumerate() {
            for (j, v) in zs.iter().enumerate() {
                normals[j * stride + p] = *v;
            }
        }
        lanes.set_row(per);
        let increments = z
            .iter()
            .map(|zs| Increment::from_standard(h, Sch::NEEDS_I10, &zs[per..2 * per]).unwrap())
            .collect();
        (start, increments, lanes)
    }

    /// The per-path kernel steps each path with its own system exactly as a batch of that
    /// path alone (`step_batch`, and so the lane kernel of a batch of one), with additive
    /// and multiplicative members side by side.
    #[test]
    fn the_per_path_kernel_equals_one_path_batches() {
        fn check<Sch: SdeScheme>(scheme: Sch) {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
            let (t, h) = (0.3, 0.05);
            let n = 11;
            let systems: Vec<Probe> = (0..n)
                .map(|p| Probe {
                    gain: if p % 3 == 0 { 0.0 } else { 0.05 * p as f64 },
                    calculus: Calculus::Ito,
                })
                .collect();
            let (start, increments, mut lanes) = filled::<Sch>(n, h, &mut rng);
            super::per_path(&scheme, &systems, t, h, &mut lanes);
            for p in 0..n {
                let mut x = [start[p]];
                scheme.step_batch(&systems[p], t, h, &mut x, &increments[p..=p]);
                let y = lanes.state(p);
                for i in 0..2 {
                    assert_eq!(x[0][i].to_bits(), y[i].to_bits(), "{} p {p}", Sch::NAME);
                }
            }
        }
        check(EulerMaruyama);
        check(StochasticHeun);
        check(Milstein);
        check(SymplecticEuler::new(1));
    }

    /// Every kernel equals building the increments and calling `step_batch`, bit for bit,
    /// for every batch size (odd ones, and more than a cache line), and the finiteness
    /// check is right.
    fn check<Sch: SdeScheme, S: StochasticSystem<2, 2>>(scheme: Sch, sys: &S) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (t, h) = (0.3, 0.05);
        for n in [1, 7, 9, 33] {
            let (start, increments, mut lanes) = filled::<Sch>(n, h, &mut rng);
            let mut expected = start.clone();
            scheme.step_batch(sys, t, h, &mut expected, &increments);
            scheme.step_lanes(sys, t, h, &mut lanes);
            for (p, x) in expected.iter().enumerate() {
                let y = lanes.state(p);
                for i in 0..2 {
                    assert_eq!(x[i].to_bits(), y[i].to_bits(), "{} n {n} p {p}", Sch::NAME);
                }
            }
            assert!(lanes.all_finite());
            for bad in [f64::INFINITY, f64::NAN, -f64::INFINITY] {
                let mut broken = lanes.clone();
                broken.set_state(n / 2, &State::<2>::new(0.0, bad));
                assert!(!broken.all_finite());
            }
        }
    }

    #[test]
    fn kernels_equal_the_batch_step() {
        let additive = Probe {
            gain: 0.0,
            calculus: Calculus::Ito,
        };
        check(EulerMaruyama, &additive);
        check(SymplecticEuler::new(1), &additive);
        check(StochasticHeun, &additive);
        check(Milstein, &additive);
        check(Sra1, &additive);
        check(Sra3, &additive);
        let ito = Probe {
            gain: 0.2,
            calculus: Calculus::Ito,
        };
        let strat = Probe {
            gain: 0.2,
            calculus: Calculus::Stratonovich,
        };
        check(EulerMaruyama, &ito);
        check(EulerMaruyama, &strat);
        check(SymplecticEuler::new(1), &ito);
        check(StochasticHeun, &strat);
        check(Milstein, &ito);
        check(Milstein, &strat);
    }

    /// The Wen–Yang lane drift equals its drift, bit for bit, with states in and out of
    /// the gap, on its edges, and non-finite.
    #[test]
    fn wen_yang_lane_drift_equals_its_drift() {
        let sys = crate::presets::ref1().unwrap();
        let b = sys.inner().mesh().backlash().half_gap();
        let x0 = [
            0.0,
            -0.0,
            b,
            -b,
            2.0 * b,
            -3.0 * b,
            0.5 * b,
            f64::NAN,
            f64::INFINITY,
        ];
        let x1 = [0.3, -0.0, 0.0, -1.0, 2.0, 1e300, -0.5, 0.0, 1.0];
        let c = sys.coeffs(1.234e-3);
        let (mut a0, mut a1) = ([0.0; 9], [0.0; 9]);
        sys.drift_lanes(0.0, &c, [&x0, &x1], [&mut a0, &mut a1]);
        for p in 0..9 {
            let mut a = State::<2>::zeros();
            sys.drift(0.0, &c, &State::<2>::new(x0[p], x1[p]), &mut a);
            assert_eq!(a[0].to_bits(), a0[p].to_bits());
            assert_eq!(a[1].to_bits(), a1[p].to_bits());
        }
    }
}
