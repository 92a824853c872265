use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::check;
#[cfg(doc)]
use crate::error::ConfigError;
use crate::error::Result;
use crate::excitation::Signal;
use crate::mesh::{Backlash, Mesh, MeshStiffness, ViscousDamping};

use super::{Deterministic, LoadInput, State, System, WenYangCoeffs};

/// One gear of a [`TransverseTorsional`] pair on its elastic bearing: mass `m` (kg), polar
/// inertia `I` (kg m²), base radius `r` (m), and the bearing's stiffness `k_b` (N/m) and
/// viscous damping `c_b` (N s/m) along the line of action.
///
/// The gear's torsional inertia enters the pair through `I / r²` (kg), its translation
/// through `m`; the bearing force along the line of action is `k_b y + c_b ẏ` (N).
///
/// ```
/// use geardyn::system::Rotor;
///
/// let pinion = Rotor::new(1.0, 5.0e-4, 0.03, 5.0e8, 100.0)?;
/// assert!((pinion.torsional_mass() - 5.0e-4 / 9.0e-4).abs() < 1e-15);
/// assert!(Rotor::new(1.0, 5.0e-4, 0.03, -1.0, 100.0).is_err()); // a negative bearing stiffness
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotor {
    mass: f64,
    inertia: f64,
    base_radius: f64,
    bearing_stiffness: f64,
    bearing_damping: f64,
}

impl Rotor {
    /// A gear of mass `mass > 0`, polar inertia `inertia > 0`, base radius
    /// `base_radius > 0`, on a bearing of stiffness `bearing_stiffness > 0` and damping
    /// `bearing_damping >= 0` along the line of action.
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] / [`ConfigError::NotPositive`] naming `mass`, `inertia`,
    /// `base_radius` or `bearing_stiffness`; [`ConfigError::NotFinite`] /
    /// [`ConfigError::Negative`] (`bearing_damping`); [`ConfigError::NotFinite`]
    /// (`torsional_mass`) if `I / r²` overflows or underflows to zero.
    pub fn new(
        mass: f64,
        inertia: f64,
        base_radius: f64,
        bearing_stiffness: f64,
        bearing_damping: f64,
    ) -> Result<Self> {
        let rotor = Self {
            mass: check::positive("mass", mass)?,
            inertia: check::positive("inertia", inertia)?,
            base_radius: check::positive("base_radius", base_radius)?,
            bearing_stiffness: check::positive("bearing_stiffness", bearing_stiffness)?,
            bearing_damping: check::non_negative("bearing_damping", bearing_damping)?,
        };
        check::positive("torsional_mass", rotor.torsional_mass())?;
        Ok(rotor)
    }
    /// The same gear on a bearing of stiffness `stiffness > 0` and damping `damping >= 0`.
    ///
    /// # Errors
    ///
    /// As [`Rotor::new`] for `bearing_stiffness` and `bearing_damping`.
    pub fn with_bearing(self, stiffness: f64, damping: f64) -> Result<Self> {
        Self::new(
            self.mass,
            self.inertia,
            self.base_radius,
            stiffness,
            damping,
        )
    }
    /// The mass `m` (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// The polar inertia `I` (kg m²).
    pub fn inertia(&self) -> f64 {
        self.inertia
    }
    /// The base radius `r` (m).
    pub fn base_radius(&self) -> f64 {
        self.base_radius
    }
    /// The bearing stiffness `k_b` (N/m).
    pub fn bearing_stiffness(&self) -> f64 {
        self.bearing_stiffness
    }
    /// The bearing damping `c_b` (N s/m).
    pub fn bearing_damping(&self) -> f64 {
        self.bearing_damping
    }
    /// The torsional inertia reduced to the line of action, `I / r²` (kg).
    pub fn torsional_mass(&self) -> f64 {
        self.inertia / (self.base_radius * self.base_radius)
    }
    /// The bearing force `k_b y + c_b ẏ` (N) at displacement `y` and velocity `ẏ`.
    #[inline]
    pub fn bearing_force(&self, y: f64, y_dot: f64) -> f64 {
        self.bearing_stiffness * y + self.bearing_damping * y_dot
    }
}

/// A spur pair with both gears on elastic bearings: the classic three-degree-of-freedom
/// transverse–torsional spur-pair model (e.g. Kahraman & Singh), with the mesh of the
/// one-degree-of-freedom models acting along the line of action.
///
/// Coordinates `q = (y_p, y_g, p)`: the pinion and gear translations along the line of
/// action and the relative torsional coordinate `p = r_p θ_p − r_g θ_g` (m). The dynamic
/// mesh deflection (transmission error) is
///
/// `δ = p + y_p − y_g = r_p θ_p − r_g θ_g + y_p − y_g`,
///
/// positive when the teeth are pressed together: the line of action points the way the
/// pinion pushes the gear, `y_p`, `y_g` are measured along it and `θ_p`, `θ_g` in the
/// driving and driven senses. The mesh force `F_m = k(t) g(δ) + c δ̇` (N, the parts of
/// [`super::WenYang`]: a [`MeshStiffness`] indexed by time, [`ViscousDamping`],
/// [`Backlash`]) pushes the pinion back and the gear forward:
///
/// `m_p ÿ_p + c_bp ẏ_p + k_bp y_p = −F_m`,
/// `m_g ÿ_g + c_bg ẏ_g + k_bg y_g = +F_m`,
/// `m_e p̈ = F(t) − F_m`,
///
/// with the equivalent mass `m_e = (I_p/r_p² · I_g/r_g²) / (I_p/r_p² + I_g/r_g²)` (kg) and
/// the load `F(t) = m_e (r_p T_p/I_p + r_g T_g/I_g)` (N) along the line of action, for a
/// driving torque `T_p` on the pinion and a resisting torque `T_g` on the gear (both
/// positive in a loaded drive; balanced, `T_g = T_p r_g/r_p` and `F = T_p/r_p`). As the
/// bearings stiffen, `y_p, y_g = O(1/k_b)` and the pair tends to the one-degree-of-freedom
/// model `δ̈ + (c/m_e) δ̇ + (k/m_e) g(δ) = F/m_e` ([`super::WenYang`] per unit mass),
/// the difference in `δ` falling as `1/k_b` (`docs/analyses.md`, "A model with
/// bearings").
///
/// State `x = (y_p, ẏ_p, y_g, ẏ_g, p, ṗ)`. The load enters the last equation with gain
/// `1/m_e`, so white noise of intensity `r` (N² s) on it is a [`super::LoadNoise`]
/// ([`LoadInput::with_noise`]). Observables: `delta`, `delta_dot`, `contact_force`
/// (`F_m`, N), `y_p`, `y_g`, and the bearing forces `k_b y + c_b ẏ` (N),
/// `bearing_force_pinion`, `bearing_force_gear`. The discontinuities are the stiffness
/// switches and the load's jumps. The linearised problem (in contact, mesh stiffness
/// `k`) is `M q̈ + C q̇ + K q = (0, 0, F)` with [`TransverseTorsional::mass_matrix`],
/// [`TransverseTorsional::damping_matrix`] and [`TransverseTorsional::stiffness_matrix`].
///
/// # Example
///
/// ```
/// use geardyn::excitation::{Constant, WhiteNoise};
/// use geardyn::mesh::{Backlash, SquareWave, ViscousDamping};
/// use geardyn::system::{LoadInput, NoiseKind, Rotor, State, StochasticSystem, System,
///     TransverseTorsional};
///
/// let pinion = Rotor::new(1.0, 5.0e-4, 0.03, 5.0e8, 200.0)?;
/// let gear = Rotor::new(2.5, 4.0e-3, 0.06, 8.0e8, 300.0)?;
/// let pair = TransverseTorsional::new(
///     pinion,
///     gear,
///     SquareWave::new(2.4e8, 1.6e8, 1.0e-3, 0.6)?,
///     ViscousDamping::new(800.0)?,
///     Backlash::new(1.0e-6)?,
///     Constant::new(2.0e3)?,
/// )?;
/// // at rest with the teeth apart only the load acts, on the torsional coordinate
/// let mut dx = State::<6>::zeros();
/// pair.drift_into(0.0, &State::<6>::zeros(), &mut dx);
/// assert!((dx[5] - 2.0e3 / pair.equivalent_mass()).abs() < 1e-9);
/// // the three natural frequencies of the linearised pair at the mean stiffness (rad/s)
/// let w = pair.natural_frequencies(2.08e8)?;
/// assert!(w[0] < w[1] && w[1] < w[2]);
/// // noise on the load, as for every model
/// let noisy = pair.with_noise(WhiteNoise::from_intensity(1.0e4)?);
/// assert_eq!(noisy.noise_kind(), NoiseKind::Additive);
/// # Ok::<(), geardyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TransverseTorsional<K, F> {
    pinion: Rotor,
    gear: Rotor,
    mesh: Mesh<K>,
    load: F,
    equivalent_mass: f64,
}

/// The observables of [`TransverseTorsional`], in order.
pub const BEARING_OBSERVABLES: &[&str] = &[
    "delta",
    "delta_dot",
    "contact_force",
    "y_p",
    "y_g",
    "bearing_force_pinion",
    "bearing_force_gear",
];

impl<K: MeshStiffness, F: Signal> TransverseTorsional<K, F> {
    /// A pair from validated parts: the pinion and the gear on their bearings, the mesh
    /// stiffness `k(t)` (N/m, indexed by time), the mesh damping `c` (N s/m), the backlash
    /// and the load `F(t)` along the line of action (N).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] / [`ConfigError::NotPositive`] (`equivalent_mass`) if
    /// `m_e` overflows or underflows (torsional masses of wildly different magnitudes).
    pub fn new(
        pinion: Rotor,
        gear: Rotor,
        stiffness: K,
        damping: ViscousDamping,
        backlash: Backlash,
        load: F,
    ) -> Result<Self> {
        let (a, b) = (pinion.torsional_mass(), gear.torsional_mass());
        let equivalent_mass = a / (a + b) * b;
        check::positive("equivalent_mass", equivalent_mass)?;
        Ok(Self {
            pinion,
            gear,
            mesh: Mesh::new(stiffness, damping, backlash),
            load,
            equivalent_mass,
        })
    }
    /// The pinion on its bearing.
    pub fn pinion(&self) -> &Rotor {
        &self.pinion
    }
    /// The gear on its bearing.
    pub fn gear(&self) -> &Rotor {
        &self.gear
    }
    /// The same pair with the pinion and the gear (and their bearings) replaced: a
    /// bearing-stiffness study.
    ///
    /// # Errors
    ///
    /// As [`TransverseTorsional::new`].
    pub fn with_rotors(self, pinion: Rotor, gear: Rotor) -> Result<Self> {
        let Mesh {
            stiffness,
            damping,
            backlash,
        } = self.mesh;
        Self::new(pinion, gear, stiffness, damping, backlash, self.load)
    }
    /// The mesh: stiffness `k(t)` (N/m), damping `c` (N s/m) and backlash `g`.
    pub fn mesh(&self) -> &Mesh<K> {
        &self.mesh
    }
    /// The load along the line of action.
    pub fn load(&self) -> &F {
        &self.load
    }
    /// The equivalent mass `m_e = (I_p/r_p² · I_g/r_g²) / (I_p/r_p² + I_g/r_g²)` (kg) of
    /// the relative torsional coordinate.
    pub fn equivalent_mass(&self) -> f64 {
        self.equivalent_mass
    }
    /// `(δ, δ̇)` from the state: `δ = p + y_p − y_g`, `δ̇ = ṗ + ẏ_p − ẏ_g`.
    #[inline]
    pub fn relative(&self, x: &State<6>) -> (f64, f64) {
        (x[4] + x[0] - x[2], x[5] + x[1] - x[3])
    }
    /// The mass matrix `M = diag(m_p, m_g, m_e)` in the coordinates `q = (y_p, y_g, p)`.
    pub fn mass_matrix(&self) -> Matrix3<f64> {
        Matrix3::from_diagonal(&Vector3::new(
            self.pinion.mass,
            self.gear.mass,
            self.equivalent_mass,
        ))
    }
    /// The stiffness matrix of the pair in contact at mesh stiffness `k_mesh` (N/m):
    /// `K = diag(k_bp, k_bg, 0) + k_mesh w wᵀ`, `w = (1, −1, 1)` (`δ = w·q`).
    pub fn stiffness_matrix(&self, k_mesh: f64) -> Matrix3<f64> {
        let diag = Vector3::new(
            self.pinion.bearing_stiffness,
            self.gear.bearing_stiffness,
            0.0,
        );
        Matrix3::from_diagonal(&diag) + mesh_direction() * mesh_direction().transpose() * k_mesh
    }
    /// The damping matrix `C = diag(c_bp, c_bg, 0) + c w wᵀ`, `w = (1, −1, 1)`.
    pub fn damping_matrix(&self) -> Matrix3<f64> {
        let diag = Vector3::new(self.pinion.bearing_damping, self.gear.bearing_damping, 0.0);
        Matrix3::from_diagonal(&diag)
            + mesh_direction() * mesh_direction().transpose() * self.mesh.damping.coefficient()
    }
    /// The undamped natural frequencies `ω₁ <= ω₂ <= ω₃` (rad/s) of the pair in contact at
    /// mesh stiffness `k_mesh >= 0` (N/m): the square roots of the eigenvalues of
    /// `M^{-1/2} K M^{-1/2}` (those of `M⁻¹K`).
    ///
    /// # Errors
    ///
    /// [`ConfigError::NotFinite`] / [`ConfigError::Negative`] (`k_mesh`).
    pub fn natural_frequencies(&self, k_mesh: f64) -> Result<[f64; 3]> {
        check::non_negative("k_mesh", k_mesh)?;
        let s = self
            .mass_matrix()
            .map(|m| if m > 0.0 { m.sqrt().recip() } else { 0.0 });
        let a = s * self.stiffness_matrix(k_mesh) * s;
        let mut w: Vec<f64> = SymmetricEigen::new(a)
            .eigenvalues
            .iter()
            .map(|l| l.max(0.0).sqrt())
            .collect();
        w.sort_by(f64::total_cmp);
        Ok([w[0], w[1], w[2]])
    }
    /// The mechanical energy (J) at `(t, x)`:
    /// `E = ½(m_p ẏ_p² + m_g ẏ_g² + m_e ṗ²) + ½(k_bp y_p² + k_bg y_g²) + k(t) G(δ)`, with
    /// `G(δ) = g(δ)²/2` the backlash potential. Without damping and load it is conserved
    /// between stiffness switches, and jumps by `½ Δk g(δ)²` at a switch.
    pub fn energy(&self, t: f64, x: &State<6>) -> f64 {
        let (delta, _) = self.relative(x);
        let (p, g) = (&self.pinion, &self.gear);
        0.5 * (p.mass * x[1] * x[1] + g.mass * x[3] * x[3] + self.equivalent_mass * x[5] * x[5])
            + 0.5 * (p.bearing_stiffness * x[0] * x[0] + g.bearing_stiffness * x[2] * x[2])
            + self.mesh.stiffness.stiffness(t) * self.mesh.backlash.potential(delta)
    }
    /// The mesh force `F_m = k g(δ) + c δ̇` (N) at stiffness `k`.
    #[inline]
    fn mesh_force(&self, k: f64, x: &[f64; 6]) -> f64 {
        let delta = x[4] + x[0] - x[2];
        let delta_dot = x[5] + x[1] - x[3];
        self.mesh.force(k, delta, delta_dot)
    }
    /// The drift of one state, shared by [`System::drift`] and [`System::drift_lanes`]
    /// (the same bits).
    #[inline(always)]
    fn accel(&self, c: &WenYangCoeffs, x: &[f64; 6]) -> [f64; 6] {
        let fm = self.mesh_force(c.stiffness, x);
        let (p, g) = (&self.pinion, &self.gear);
        [
            x[1],
            (-fm - p.bearing_force(x[0], x[1])) / p.mass,
            x[3],
            (fm - g.bearing_force(x[2], x[3])) / g.mass,
            x[5],
            (c.load - fm) / self.equivalent_mass,
        ]
    }
}

/// `w = (1, −1, 1)`: `δ = w · (y_p, y_g, p)`.
fn mesh_direction() -> Vector3<f64> {
    Vector3::new(1.0, -1.0, 1.0)
}

impl<K: MeshStiffness, F: Signal> System<6> for TransverseTorsional<K, F> {
    /// `k(t)` (N/m) and `F(t)` (N).
    type Coeffs = WenYangCoeffs;
    const OBSERVABLES: &'static [&'static str] = BEARING_OBSERVABLES;

    #[inline]
    fn coeffs(&self, t: f64) -> WenYangCoeffs {
        WenYangCoeffs::at(&self.mesh, &self.load, t)
    }

    #[inline]
    fn drift(&self, _t: f64, c: &WenYangCoeffs, x: &State<6>, out: &mut State<6>) {
        let a = self.accel(c, &[x[0], x[1], x[2], x[3], x[4], x[5]]);
        for (o, v) in out.iter_mut().zip(a) {
            *o = v;
        }
    }

    #[inline]
    fn drift_lanes(&self, _t: f64, c: &WenYangCoeffs, x: [&[f64]; 6], out: [&mut [f64]; 6]) {
        let n = out.iter().map(|lane| lane.len()).min().unwrap_or(0);
        let [x0, x1, x2, x3, x4, x5] = x.map(|lane| &lane[..n]);
        let [o0, o1, o2, o3, o4, o5] = out;
        let (o0, o1, o2) = (&mut o0[..n], &mut o1[..n], &mut o2[..n]);
        let (o3, o4, o5) = (&mut o3[..n], &mut o4[..n], &mut o5[..n]);
        for i in 0..n {
            let a = self.accel(c, &[x0[i], x1[i], x2[i], x3[i], x4[i], x5[i]]);
            o0[i] = a[0];
            o1[i] = a[1];
            o2[i] = a[2];
            o3[i] = a[3];
            o4[i] = a[4];
            o5[i] = a[5];
        }
    }

    fn next_discontinuity(&self, t: f64) -> Option<f64> {
        WenYangCoeffs::next_discontinuity(&self.mesh, &self.load, t)
    }

    fn observe(&self, t: f64, x: &State<6>, out: &mut [f64]) {
        let (delta, delta_dot) = self.relative(x);
        let s = [x[0], x[1], x[2], x[3], x[4], x[5]];
        let values = [
            delta,
            delta_dot,
            self.mesh_force(self.mesh.stiffness.stiffness(t), &s),
            x[0],
            x[2],
            self.pinion.bearing_force(x[0], x[1]),
            self.gear.bearing_force(x[2], x[3]),
        ];
        for (o, v) in out.iter_mut().zip(values) {
            *o = v;
        }
    }

    /// The exact Jacobian–vector product: with `dF_m = k g'(δ) dδ + c dδ̇` the drift is
    /// linear in the state on each side of the gap.
    #[inline]
    fn jvp_into(&self, t: f64, x: &State<6>, v: &State<6>, out: &mut State<6>) {
        let (delta, _) = self.relative(x);
        let k = self.mesh.stiffness.stiffness(t) * self.mesh.backlash.slope(delta);
        let (dd, dd_dot) = self.relative(v);
        let dfm = k * dd + self.mesh.damping.force(dd_dot);
        let (p, g) = (&self.pinion, &self.gear);
        out[0] = v[1];
        out[1] = (-dfm - p.bearing_force(v[0], v[1])) / p.mass;
        out[2] = v[3];
        out[3] = (dfm - g.bearing_force(v[2], v[3])) / g.mass;
        out[4] = v[5];
        out[5] = -dfm / self.equivalent_mass;
    }
}

impl<K: MeshStiffness, F: Signal> Deterministic for TransverseTorsional<K, F> {}

impl<K: MeshStiffness, F: Signal> LoadInput<6> for TransverseTorsional<K, F> {
    /// `1/m_e`: the load acts on the relative torsional coordinate.
    fn load_gain(&self) -> f64 {
        1.0 / self.equivalent_mass
    }
    /// `load / m_e`, as the drift divides.
    #[inline]
    fn load_entry(&self, load: f64) -> f64 {
        load / self.equivalent_mass
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{ConfigError, Error};
    use crate::excitation::{Constant, WhiteNoise};
    use crate::mesh::SquareWave;
    use crate::system::StochasticSystem;
    use nalgebra::SMatrix;

    fn pair() -> TransverseTorsional<SquareWave, Constant> {
        TransverseTorsional::new(
            Rotor::new(1.0, 5.0e-4, 0.03, 5.0e8, 200.0).unwrap(),
            Rotor::new(2.5, 4.0e-3, 0.06, 8.0e8, 300.0).unwrap(),
            SquareWave::new(2.4e8, 1.6e8, 1.0e-3, 0.6).unwrap(),
            ViscousDamping::new(800.0).unwrap(),
            Backlash::new(1.0e-6).unwrap(),
            Constant::new(2.0e3).unwrap(),
        )
        .unwrap()
    }

    /// States with `δ = (s − 2.5) µm`, `s = −4, …, 4`: in contact on both sides and in the
    /// gap, never within 0.5 µm of its edges.
    fn states() -> Vec<State<6>> {
        (0..9)
            .map(|i| {
                let s = f64::from(i) - 4.0;
                State::<6>::from_column_slice(&[
                    -3.0e-6 * s,
                    0.01 * s,
                    2.5e-6,
                    -0.02 * s,
                    4.0e-6 * s,
                    0.03,
                ])
            })
            .collect()
    }

    #[test]
    fn drift_lanes_equals_drift_bit_for_bit() {
        let sys = pair();
        let xs = states();
        for t in [0.0, 0.7e-3] {
            let c = sys.coeffs(t);
            let lanes: Vec<Vec<f64>> = (0..6).map(|i| xs.iter().map(|x| x[i]).collect()).collect();
            let mut outs = vec![vec![0.0; xs.len()]; 6];
            {
                let [a, b, cc, d, e, f] = &mut outs[..] else {
                    unreachable!()
                };
                sys.drift_lanes(
                    t,
                    &c,
                    [
                        &lanes[0], &lanes[1], &lanes[2], &lanes[3], &lanes[4], &lanes[5],
                    ],
                    [a, b, cc, d, e, f],
                );
            }
            for (p, x) in xs.iter().enumerate() {
                let mut a = State::<6>::zeros();
                sys.drift(t, &c, x, &mut a);
                for i in 0..6 {
                    assert_eq!(outs[i][p].to_bits(), a[i].to_bits());
                }
            }
        }
    }

    #[test]
    fn jacobian_matches_a_central_difference() {
        let sys = pair();
        for x in states() {
            for j in 0..6 {
                let mut v = State::<6>::zeros();
                v[j] = 1.0;
                let mut exact = State::<6>::zeros();
                sys.jvp_into(0.0, &x, &v, &mut exact);
                // a central difference of the drift, small enough to stay on one side of the gap
                let eps = 1.0e-9;
                let (mut fp, mut fm) = (State::<6>::zeros(), State::<6>::zeros());
                sys.drift_into(0.0, &(x + v * eps), &mut fp);
                sys.drift_into(0.0, &(x - v * eps), &mut fm);
                let fd = (fp - fm) / (2.0 * eps);
                for i in 0..6 {
                    let scale = exact[i].abs().max(1.0);
                    assert!(
                        (fd[i] - exact[i]).abs() < 1e-6 * scale,
                        "J[{i}][{j}]: {} vs {}",
                        fd[i],
                        exact[i]
                    );
                }
            }
        }
    }

    #[test]
    fn observables_discontinuities_and_noise() {
        let sys = pair();
        let x = State::<6>::from_column_slice(&[-1.0e-6, 0.1, 2.0e-6, -0.2, 1.5e-5, 0.3]);
        let mut o = [0.0; 7];
        sys.observe(0.7e-3, &x, &mut o);
        let delta = 1.5e-5 - 1.0e-6 - 2.0e-6;
        let delta_dot = 0.3 + 0.1 + 0.2;
        assert!((o[0] - delta).abs() < 1e-20 && (o[1] - delta_dot).abs() < 1e-15);
        let fm = 1.6e8 * (delta - 1.0e-6) + 800.0 * delta_dot;
        assert!((o[2] - fm).abs() < 1e-9 * fm.abs());
        assert_eq!((o[3], o[4]), (x[0], x[2]));
        assert!((o[5] - (5.0e8 * -1.0e-6 + 200.0 * 0.1)).abs() < 1e-9);
        assert!((o[6] - (8.0e8 * 2.0e-6 - 300.0 * 0.2)).abs() < 1e-9);
        assert_eq!(o.len(), BEARING_OBSERVABLES.len());
        // the stiffness switches are forwarded
        let w = sys.next_discontinuity(0.1e-3).unwrap();
        assert!((w - 0.6e-3).abs() < 1e-18);
        // load noise: √r / m_e on the last equation only
        let noisy = sys
            .clone()
            .with_noise(WhiteNoise::from_intensity(1.0e4).unwrap());
        let mut b = SMatrix::<f64, 6, 1>::zeros();
        noisy.diffusion(0.0, &noisy.coeffs(0.0), &x, &mut b);
        for i in 0..5 {
            assert_eq!(b[i], 0.0);
        }
        assert!((b[5] - 100.0 / sys.equivalent_mass()).abs() < 1e-12 * b[5]);
    }

    #[test]
    fn equivalent_mass_and_bad_input() {
        let sys = pair();
        let (a, b) = (5.0e-4 / 9.0e-4, 4.0e-3 / 3.6e-3);
        assert!((sys.equivalent_mass() - a * b / (a + b)).abs() < 1e-15);
        assert!(matches!(
            Rotor::new(f64::NAN, 1.0, 1.0, 1.0, 0.0),
            Err(Error::Config(ConfigError::NotFinite { name: "mass", .. }))
        ));
        assert!(matches!(
            Rotor::new(1.0, 1.0, 1.0, 1.0, -1.0),
            Err(Error::Config(ConfigError::Negative {
                name: "bearing_damping",
                ..
            }))
        ));
        assert!(matches!(
            Rotor::new(1.0, 1.0e300, 1.0e-300, 1.0, 0.0),
            Err(Error::Config(ConfigError::NotFinite {
                name: "torsional_mass",
                ..
            }))
        ));
        assert!(matches!(
            sys.natural_frequencies(-1.0),
            Err(Error::Config(ConfigError::Negative { name: "k_mesh", .. }))
        ));
    }
}
