//! Central composite designs over k = 2…5 factors in coded variables, and their map to the
//! natural values of the fitted law parameters.
//!
//! ```text
//! CCD = factorial core (n_f points at ±1) + 2k axial points (±α on each axis) + n_c centres
//! core: full 2^k for k ≤ 4; for k = 5 the half fraction 2^(5−1) with E = ABCD
//!       (defining relation I = ABCDE, resolution V: no main effect or two-factor
//!       interaction aliased with another, so every term of the quadratic is estimable)
//! α:    rotatable α = n_f^(1/4) (√2, 2^(3/4), 2, 2 for k = 2…5 with the cores above);
//!       face-centred α = 1; inscribed: the rotatable design scaled by 1/α
//! runs: n_f + 2k + n_c ≥ (k+1)(k+2)/2 terms of the quadratic surface
//! coded x ↔ natural p:  p_j = c_j + x_j h_j  (linear), ln p_j = ln c_j + x_j ln h_j  (log)
//! ```
use serde::{Deserialize, Serialize};

use crate::error::InputError;

/// Fewest and most factors of a design.
pub const FACTORS: std::ops::RangeInclusive<usize> = 2..=5;

/// Variant of the central composite design.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum CcdKind {
    /// Circumscribed, rotatable: factorial points at ±1 (the range ends), axial at
    /// ±α = ±n_f^(1/4) (±√2 for two factors).
    #[default]
    Rotatable,
    /// Face-centred: axial points at ±1 (not rotatable).
    FaceCentred,
    /// Inscribed, rotatable: axial points at ±1 (the range ends), factorial at ±1/α.
    Inscribed,
}

/// The factorial core of a design.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Core {
    /// The smallest core that keeps the full quadratic estimable: the full 2^k for
    /// k ≤ 4, the half fraction for k = 5.
    #[default]
    Auto,
    /// The full factorial 2^k.
    Full,
    /// The half fraction 2^(k−1), the last factor the product of the others (resolution
    /// k): resolution V, so allowed, only for k = 5. For k = 4 (resolution IV) it aliases
    /// two-factor interactions with each other and the quadratic is not estimable; for
    /// k = 3 (resolution III) it aliases each main effect with a two-factor interaction,
    /// which only the axial points then separate (estimable, a small composite design, but
    /// not the resolution V core this project keeps).
    Half,
}

/// A central composite design over `factors` factors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Ccd {
    /// Variant.
    pub kind: CcdKind,
    /// Number of factors k (2…5).
    pub factors: usize,
    /// The factorial core as resolved ([`Core::Full`] or [`Core::Half`], never `Auto`).
    pub core: Core,
    /// Centre replicates (≥ 1).
    pub centre: usize,
}

/// Terms of the full quadratic in k variables: 1 + k + k(k+1)/2.
pub fn quadratic_terms(k: usize) -> usize {
    1 + k + k * (k + 1) / 2
}

impl Ccd {
    /// A validated design: 2 ≤ k ≤ 5, 1 ≤ centre ≤ 100, and a core of resolution V or
    /// more. `centre` 0 is taken as 1.
    ///
    /// # Errors
    /// [`InputError::Requirement`] naming `factors`, `centre` or `core`.
    pub fn new(kind: CcdKind, factors: usize, core: Core, centre: usize) -> Result<Self, InputError> {
        InputError::require(
            FACTORS.contains(&factors),
            "factors",
            "2 to 5 fitted parameters (design factors)",
            factors,
        )?;
        let centre = centre.max(1);
        InputError::require((1..=100).contains(&centre), "centre", "1 ≤ centre points ≤ 100", centre)?;
        let core = match core {
            Core::Auto if factors >= 5 => Core::Half,
            Core::Auto => Core::Full,
            c => c,
        };
        InputError::require(
            core == Core::Full || factors >= 5,
            "core",
            "a half-fraction core only for 5 factors (2^(5−1), E = ABCD, resolution V); with 4 factors \
             it aliases two-factor interactions (the quadratic is not estimable), with 3 main effects \
             with interactions (resolution III)",
            format!("half fraction with {factors} factors"),
        )?;
        Ok(Self {
            kind,
            factors,
            core,
            centre,
        })
    }

    /// The paper's design: two factors, full core.
    pub fn two_factor(kind: CcdKind, centre: usize) -> Self {
        Self {
            kind,
            factors: 2,
            core: Core::Full,
            centre: centre.max(1),
        }
    }

    /// Points of the factorial core n_f.
    pub fn factorial_points(&self) -> usize {
        match self.core {
            Core::Half => 1 << (self.factors - 1),
            _ => 1 << self.factors,
        }
    }

    /// The generator of a fractional core, in words (None for a full core).
    pub fn generator(&self) -> Option<String> {
        (self.core == Core::Half).then(|| {
            let letters: String = (0..self.factors - 1).map(|j| (b'A' + j as u8) as char).collect();
            format!("{} = {letters}", (b'A' + (self.factors - 1) as u8) as char)
        })
    }

    /// The axial distance α in coded units where the factorial points sit at ±1:
    /// n_f^(1/4) for the rotatable and inscribed variants (the inscribed design is that one
    /// scaled by 1/α), 1 face-centred. For two factors √√4 = √2 exactly.
    pub fn alpha(&self) -> f64 {
        match self.kind {
            CcdKind::Rotatable | CcdKind::Inscribed => (self.factorial_points() as f64).sqrt().sqrt(),
            CcdKind::FaceCentred => 1.0,
        }
    }

    /// Largest |coded coordinate| of the design's points: α (rotatable) or 1.
    pub fn extent(&self) -> f64 {
        match self.kind {
            CcdKind::Rotatable => self.alpha(),
            _ => 1.0,
        }
    }

    /// Runs of one design: n_f + 2k + centre.
    pub fn runs(&self) -> usize {
        self.factorial_points() + 2 * self.factors + self.centre
    }

    /// The coded points: the factorial core in standard order (factor j's sign from bit j of
    /// the run index; for a half fraction the last factor is the product of the others),
    /// then per factor its axial points −α and +α, then the centre replicates.
    pub fn points(&self) -> Vec<Vec<f64>> {
        let (k, a) = (self.factors, self.alpha());
        let base = if self.core == Core::Half { k - 1 } else { k };
        let mut pts = Vec::with_capacity(self.runs());
        for run in 0..(1usize << base) {
            let mut p: Vec<f64> = (0..base).map(|j| if run >> j & 1 == 1 { 1.0 } else { -1.0 }).collect();
            if base < k {
                p.push(p.iter().product());
            }
            pts.push(p);
        }
        for j in 0..k {
            for s in [-a, a] {
                let mut p = vec![0.0; k];
                p[j] = s;
                pts.push(p);
            }
        }
        pts.extend(std::iter::repeat_n(vec![0.0; k], self.centre));
        if self.kind == CcdKind::Inscribed {
            for p in &mut pts {
                p.iter_mut().for_each(|v| *v /= a);
            }
        }
        pts
    }
}

/// How a parameter's range maps to the coded ±1 of a design.
///
/// **Why K₀ is coded in log space by default.** K₀ is a penalty-like stiffness: what is
/// known about it is its order of magnitude, and a sensible range spans one to two decades
/// (100–10 000 N/mm³). Coded linearly, the range's centre sits near its upper end in
/// decades and a rotatable design's axial point −√2 lands below zero (100–10 000: centre
/// 5050, half-width 4950, axial point 5050 − 1.414·4950 = −1950 N/mm³), a law that does not
/// exist. Coded in log K₀, the centre is the geometric mean, every design point is positive
/// and the quadratic surface of Eq. 5.1 is fitted where the response changes evenly (per
/// decade rather than per N/mm³). τ_cr is a strength known to within tens of percent: it
/// stays linear.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Scale {
    /// Coded ±1 at the range's ends, linear in the value between.
    Linear,
    /// Coded ±1 at the range's ends, linear in the logarithm of the value between (the
    /// centre is the geometric mean of the ends).
    #[default]
    Log,
}

impl Scale {
    /// The coordinate in which the map is linear.
    fn forward(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::Log => v.ln(),
        }
    }

    /// The value of a coordinate of [`Self::forward`].
    fn back(self, u: f64) -> f64 {
        match self {
            Scale::Linear => u,
            Scale::Log => u.exp(),
        }
    }

    /// Natural value of coded `c` in `range`.
    fn natural(self, range: [f64; 2], c: f64) -> f64 {
        let [lo, hi] = range.map(|v| self.forward(v));
        self.back(0.5 * (lo + hi) + 0.5 * (hi - lo) * c)
    }

    /// Coded value of natural `v` in `range`.
    fn coded(self, range: [f64; 2], v: f64) -> f64 {
        let [lo, hi] = range.map(|v| self.forward(v));
        (self.forward(v) - 0.5 * (lo + hi)) / (0.5 * (hi - lo))
    }

    /// `range` recentred on the natural value `centre`, its half-width (in the coded
    /// coordinate) scaled by `factor`.
    fn recentred(self, range: [f64; 2], centre: f64, factor: f64) -> [f64; 2] {
        let [lo, hi] = range.map(|v| self.forward(v));
        let (c, half) = (self.forward(centre), 0.5 * (hi - lo) * factor);
        [self.back(c - half), self.back(c + half)]
    }
}

/// One design factor: a law parameter by its name ([`crate::cohesive::CohesiveLaw::parameter_names`]),
/// its natural range (coded ±1) and how the range is coded.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Factor {
    /// The law parameter's name, e.g. `tau_i`, `k0_i`, `g_ic` of the bilinear law.
    pub name: String,
    /// Natural range [low, high] in the parameter's unit.
    pub range: [f64; 2],
    /// Coding of the range.
    pub scale: Scale,
}

impl Factor {
    /// A factor; the range is checked by [`Region::from_factors`].
    pub fn new(name: &str, range: [f64; 2], scale: Scale) -> Self {
        Self {
            name: name.to_string(),
            range,
            scale,
        }
    }
}

/// Name of τ_cr (mode I) in the bilinear law's parameter vector.
pub const TAU_I: &str = "tau_i";
/// Name of K₀ (mode I) in the bilinear law's parameter vector.
pub const K0_I: &str = "k0_i";

/// The design region: one [`Factor`] per fitted parameter, each range mapped to coded ±1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// The factors, in the order of the coded coordinates.
    pub factors: Vec<Factor>,
}

impl Region {
    /// The paper's two-factor region: τ_cr (`tau_i`, linear) and K₀ (`k0_i`, log coded by
    /// default, see [`Scale`]); 0 < lo < hi for both.
    ///
    /// # Errors
    /// As [`Self::from_factors`].
    pub fn new(tau: [f64; 2], k0: [f64; 2]) -> Result<Self, InputError> {
        // named as the command line's --tau-range and --k0-range
        for (name, r) in [("tau range", tau), ("k0 range", k0)] {
            InputError::require(
                r[0].is_finite() && r[1].is_finite() && r[0] > 0.0 && r[1] > r[0],
                name,
                "0 < low < high",
                format!("{r:?}"),
            )?;
        }
        Self::from_factors(vec![
            Factor::new(TAU_I, tau, Scale::Linear),
            Factor::new(K0_I, k0, Scale::Log),
        ])
    }

    /// A validated region: 1 to 5 factors with distinct names (a design needs 2 to 5,
    /// [`FACTORS`]; one factor is refined without a design), each range finite with
    /// 0 < low < high (every law parameter is positive).
    ///
    /// # Errors
    /// [`InputError::Requirement`] naming the factor.
    pub fn from_factors(factors: Vec<Factor>) -> Result<Self, InputError> {
        InputError::require(
            (1..=*FACTORS.end()).contains(&factors.len()),
            "factors",
            "1 to 5 fitted parameters (2 to 5 design factors, or one refined alone)",
            factors.len(),
        )?;
        for (i, f) in factors.iter().enumerate() {
            let r = f.range;
            InputError::require(
                r[0].is_finite() && r[1].is_finite() && r[0] > 0.0 && r[1] > r[0],
                "factor range",
                "0 < low < high",
                format!("{} {r:?}", f.name),
            )?;
            InputError::require(
                factors[..i].iter().all(|g| g.name != f.name),
                "factors",
                "each parameter once",
                format!("{} twice", f.name),
            )?;
        }
        Ok(Self { factors })
    }

    /// Number of factors k.
    pub fn dim(&self) -> usize {
        self.factors.len()
    }

    /// The factor names, in order.
    pub fn names(&self) -> Vec<String> {
        self.factors.iter().map(|f| f.name.clone()).collect()
    }

    /// The same ranges with the factor `name` coded on `scale` (unchanged if there is none).
    pub fn with_scale(mut self, name: &str, scale: Scale) -> Self {
        self.factors
            .iter_mut()
            .filter(|f| f.name == name)
            .for_each(|f| f.scale = scale);
        self
    }

    /// Whether the natural point `p` lies in the ranges (ends included).
    pub fn contains(&self, p: &[f64]) -> bool {
        self.factors
            .iter()
            .zip(p)
            .all(|(f, v)| (f.range[0]..=f.range[1]).contains(v))
    }

    /// Natural values of a coded point.
    pub fn natural(&self, x: &[f64]) -> Vec<f64> {
        self.factors
            .iter()
            .zip(x)
            .map(|(f, &c)| f.scale.natural(f.range, c))
            .collect()
    }

    /// Coded point of natural values.
    pub fn coded(&self, p: &[f64]) -> Vec<f64> {
        self.factors
            .iter()
            .zip(p)
            .map(|(f, &v)| f.scale.coded(f.range, v))
            .collect()
    }

    /// The region recentred on coded `x` and scaled by `factor` (in the coded coordinates:
    /// a log-coded range keeps its ratio of ends raised to `factor`).
    pub fn recentred(&self, x: &[f64], factor: f64) -> Self {
        let c = self.natural(x);
        Self {
            factors: (self.factors.iter().zip(c))
                .map(|(f, c)| Factor {
                    range: f.scale.recentred(f.range, c, factor),
                    ..f.clone()
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ccd(kind: CcdKind, k: usize, centre: usize) -> Ccd {
        Ccd::new(kind, k, Core::Auto, centre).unwrap()
    }

    #[test]
    fn rejects_empty_and_negative_ranges_and_bad_factor_lists() {
        assert!(Region::new([5.0, 5.0], [1.0, 2.0]).is_err());
        assert!(Region::new([-1.0, 5.0], [1.0, 2.0]).is_err());
        assert!(Region::new([1.0, 5.0], [f64::NAN, 2.0]).is_err());
        let f = |n: &str| Factor::new(n, [1.0, 2.0], Scale::Linear);
        let e = Region::from_factors(Vec::new()).unwrap_err().to_string();
        assert!(e.contains("1 to 5") && e.contains("got 0"), "{e}");
        assert_eq!(Region::from_factors(vec![f("tau_i")]).unwrap().dim(), 1);
        let six = ["a", "b", "c", "d", "e", "f"].map(f).to_vec();
        assert!(Region::from_factors(six).is_err());
        let e = Region::from_factors(vec![f("tau_i"), f("tau_i")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("tau_i twice"), "{e}");
    }

    /// The two-factor design point for point as the paper's fit has always used it, and the
    /// rotatable one on one circle of radius √2.
    #[test]
    fn two_factor_design_is_the_papers() {
        let pts = ccd(CcdKind::Rotatable, 2, 3).points();
        let s = std::f64::consts::SQRT_2;
        let want = [
            [-1.0, -1.0],
            [1.0, -1.0],
            [-1.0, 1.0],
            [1.0, 1.0],
            [-s, 0.0],
            [s, 0.0],
            [0.0, -s],
            [0.0, s],
        ];
        assert_eq!(pts.len(), 11);
        for (p, w) in pts.iter().zip(&want) {
            assert_eq!(p.as_slice(), w.as_slice());
        }
        assert!(pts[8..].iter().all(|p| p == &[0.0, 0.0]));
        let face = ccd(CcdKind::FaceCentred, 2, 1).points();
        assert!(face.iter().flatten().all(|v| v.abs() <= 1.0));
        let ins = ccd(CcdKind::Inscribed, 2, 1).points();
        assert!(ins.iter().all(|p| (p[0] * p[0] + p[1] * p[1]).sqrt() <= 1.0 + 1e-15));
    }

    /// Run counts, α and the rotatability moment condition Σ x_i⁴ = 3 Σ x_i² x_j² (i ≠ j)
    /// of every k; the inscribed design within ±1.
    #[test]
    fn designs_over_k_factors_are_rotatable_with_the_stated_runs() {
        // (k, n_f, α⁴)
        for (k, nf, runs) in [(2, 4, 9), (3, 8, 15), (4, 16, 25), (5, 16, 27)] {
            let d = ccd(CcdKind::Rotatable, k, 1);
            assert_eq!((d.factorial_points(), d.runs()), (nf, runs), "k = {k}");
            assert!((d.alpha().powi(4) - nf as f64).abs() < 1e-12);
            let pts = d.points();
            assert_eq!(pts.len(), runs);
            assert!(pts.len() > quadratic_terms(k));
            for i in 0..k {
                let m4: f64 = pts.iter().map(|p| p[i].powi(4)).sum();
                for j in (0..k).filter(|&j| j != i) {
                    let m22: f64 = pts.iter().map(|p| p[i] * p[i] * p[j] * p[j]).sum();
                    assert!((m4 - 3.0 * m22).abs() < 1e-12, "k = {k}: {m4} against 3·{m22}");
                }
            }
            let ins = ccd(CcdKind::Inscribed, k, 1).points();
            assert!(ins.iter().flatten().all(|v| v.abs() <= 1.0 + 1e-15));
        }
        assert_eq!(ccd(CcdKind::Rotatable, 5, 1).generator().as_deref(), Some("E = ABCD"));
        assert_eq!(ccd(CcdKind::Rotatable, 4, 1).generator(), None);
        let full5 = Ccd::new(CcdKind::Rotatable, 5, Core::Full, 1).unwrap();
        assert_eq!((full5.runs(), full5.alpha()), (43, 32f64.sqrt().sqrt()));
    }

    /// The k = 5 half fraction is of resolution V: over its 16 runs every main effect and
    /// two-factor interaction column is orthogonal to every other one, and E = ABCD.
    #[test]
    fn half_fraction_core_is_resolution_five() {
        let d = ccd(CcdKind::FaceCentred, 5, 1);
        let core = &d.points()[..16];
        assert!(core.iter().all(|p| p[4] == p[0] * p[1] * p[2] * p[3]));
        let mut columns: Vec<Vec<f64>> = (0..5).map(|i| core.iter().map(|p| p[i]).collect()).collect();
        for i in 0..5 {
            for j in i + 1..5 {
                columns.push(core.iter().map(|p| p[i] * p[j]).collect());
            }
        }
        for (a, ca) in columns.iter().enumerate() {
            for cb in &columns[a + 1..] {
                let dot: f64 = ca.iter().zip(cb).map(|(x, y)| x * y).sum();
                assert_eq!(dot, 0.0);
            }
        }
    }

    #[test]
    fn bad_designs_are_refused_by_name() {
        for k in [1, 6] {
            let e = Ccd::new(CcdKind::Rotatable, k, Core::Auto, 1).unwrap_err().to_string();
            assert!(e.contains("factors") && e.contains("2 to 5"), "{e}");
        }
        for k in [2, 3, 4] {
            let e = Ccd::new(CcdKind::Rotatable, k, Core::Half, 1).unwrap_err().to_string();
            assert!(e.contains("core") && e.contains("resolution V"), "{e}");
        }
        assert!(Ccd::new(CcdKind::Rotatable, 3, Core::Auto, 101).is_err());
    }

    #[test]
    fn coded_natural_round_trip() {
        let r = Region::new([8.0, 16.0], [1000.0, 5000.0])
            .unwrap()
            .with_scale(K0_I, Scale::Linear);
        assert_eq!(r.natural(&[0.0, 0.0]), [12.0, 3000.0]);
        assert_eq!(r.natural(&[1.0, -1.0]), [16.0, 1000.0]);
        let p = r.coded(&[10.0, 4000.0]);
        assert!((p[0] + 0.5).abs() < 1e-15 && (p[1] - 0.5).abs() < 1e-15);
        assert!(r.contains(&[10.0, 4000.0]) && !r.contains(&[10.0, 6000.0]));
    }

    /// Log-coded K₀: ±1 at the ends, 0 at the geometric mean, every point of a rotatable
    /// design over 100–10 000 positive (linear coding puts its axial point at −1950);
    /// natural, coded and recentred agree.
    #[test]
    fn log_coded_k0_keeps_a_wide_rotatable_design_positive() {
        let r = Region::new([8.0, 16.0], [100.0, 10_000.0]).unwrap();
        assert_eq!(r.factors[1].scale, Scale::Log, "log by default");
        let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-12;
        assert!(close(r.natural(&[0.0, 0.0])[1], 1000.0));
        assert!(close(r.natural(&[0.0, 1.0])[1], 10_000.0) && close(r.natural(&[0.0, -1.0])[1], 100.0));
        let a = ccd(CcdKind::Rotatable, 2, 1).alpha();
        // 1000 · 100^(−√2/2) = 38.5 N/mm³
        assert!(close(r.natural(&[0.0, -a])[1], 1000.0 * 10f64.powf(-2.0 * a / 2.0)));
        let linear = r.clone().with_scale(K0_I, Scale::Linear);
        let axial = linear.natural(&[0.0, -a])[1];
        assert!((axial + 1950.0).abs() < 1.0, "{axial}");
        for x in ccd(CcdKind::Rotatable, 2, 1).points() {
            let p = r.natural(&x);
            assert!(p[1] > 0.0);
            let back = r.coded(&p);
            assert!((back[0] - x[0]).abs() < 1e-12 && (back[1] - x[1]).abs() < 1e-12);
        }
        // recentred on coded (0.5, 0.5) at half size: centre at the old natural point,
        // K₀ ends at centre ×/÷ 10^(0.5)
        let n = r.recentred(&[0.5, 0.5], 0.5);
        let c = r.natural(&[0.5, 0.5]);
        let nc = n.natural(&[0.0, 0.0]);
        assert!(close(nc[0], c[0]) && close(nc[1], c[1]));
        let (t, k) = (n.factors[0].range, n.factors[1].range);
        assert!(close(k[1] / k[0], 10.0) && close(t[1] - t[0], 4.0));
    }
}
