//! Particle spacings from a tolerance on the peak load (`[discretization] tolerance`), and the
//! coarser level of a config for the a-posteriori estimate of its discretization error.
//!
//! ```text
//! a priori:   dx = dy = min( h / n_h(tol),  l_cz / n_l(tol) ),   dxc = dx / 4
//!             n(tol) = n(10⁻³) · (10⁻³ / tol)^{1/p},   p = 3,  n_h(10⁻³) = 12.7,  n_l(10⁻³) = 10
//!             l_cz = (E′ h³ G_c / τ²)^{1/4}  (per mode present; the shortest)
//! a posteriori (analysis::discretization_error): the same run on every spacing × 1.5
//! ```
//!
//! Square particles (dx = dy) everywhere: on the arms of a DCB a particle aspect ratio
//! dx/dy ≠ 1 adds an error whose sign follows dx/dy − 1 and that refining at the same ratio
//! removes only slowly (docs/error_budget.md), while square particles converge from one side
//! at about third order in the peak (−0.27, −0.19, −0.08 % at dx = 1.5, 1.27, 1 mm on the paper
//! specimen, h = 12.7 mm). The rule's constants are those measurements: at h/dx = 12.7 the
//! paper specimen's peak is within −0.08 % of the converged reference and Pirondi's (h = 10,
//! h/dx = 10) within −0.07 %, so 12.7 particles across the arm meet a tolerance of 10⁻³ on
//! both. The process-zone bound is a choice, not a measurement (no shipped case reaches it:
//! the paper specimen has 27 particles over l_cz = 27.3 mm, Pirondi 43): a cohesive zone
//! shorter than 10 particles is resolved by the bulk no better than by the traction points.
//! The a-posteriori check guards what the rule does not know.
use super::DcbConfig;
use crate::error::InputError;
use crate::material::{Elastic, Material, Plane};

/// Tolerance at which the rule's particle counts were measured.
const REFERENCE_TOLERANCE: f64 = 1e-3;
/// Particles across an arm thickness h at the reference tolerance.
const ARM_PARTICLES: f64 = 12.7;
/// Particles over the process-zone length l_cz at the reference tolerance.
const PROCESS_ZONE_PARTICLES: f64 = 10.0;
/// Order of convergence of the peak load on square particles (measured 3.0 between dx = 1.5
/// and 1 mm on the paper specimen, docs/error_budget.md): it scales the particle counts with
/// the tolerance, and it is the order of the a-posteriori Richardson estimate.
pub const SQUARE_PEAK_ORDER: f64 = 3.0;
/// Traction points per particle spacing on the crack path (finer changes the peak by ≤ 0.02
/// point, docs/error_budget.md).
const TRACTION_POINTS_PER_PARTICLE: f64 = 4.0;
/// Ratio of every spacing of the coarser level of the a-posteriori check.
pub const COARSE_RATIO: f64 = 1.5;
/// Tolerances a config may ask for: finer than 10⁻⁵ asks for models beyond this machine
/// (the memory estimate refuses them anyway), coarser than 5 % is not an answer to stand behind.
pub const TOLERANCE_RANGE: [f64; 2] = [1e-5, 0.05];

/// Checks a tolerance against [`TOLERANCE_RANGE`].
pub fn check_tolerance(tolerance: f64, field: &'static str) -> Result<(), InputError> {
    InputError::require(
        (TOLERANCE_RANGE[0]..=TOLERANCE_RANGE[1]).contains(&tolerance),
        field,
        "1e-5 ≤ tolerance ≤ 0.05 (relative peak-load error)",
        tolerance,
    )
}

/// The spacings a tolerance asks for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToleranceSpacing {
    /// Adherend dx = dy \[mm\].
    pub adherend_mm: f64,
    /// Cohesive-line (traction-point) spacing on the crack path \[mm\].
    pub cohesive_mm: f64,
    /// The shortest process-zone length of the modes present \[mm\].
    pub process_zone_mm: f64,
}

/// The process-zone length of a slender DCB (the module's l_cz) for one mode.
pub fn process_zone_length(e_prime: f64, h: f64, g_c: f64, tau: f64) -> f64 {
    (e_prime * h.powi(3) * g_c / (tau * tau)).powf(0.25)
}

impl DcbConfig {
    /// E′ of the arms along x₁ in the config's plane state.
    fn plane_modulus(&self) -> f64 {
        let plane = self.numerics.unwrap_or_default().plane;
        match self.adherend {
            Material::Isotropic(Elastic { e, nu }) => match plane {
                Plane::Strain => e / (1.0 - nu * nu),
                Plane::Stress => e,
            },
            Material::Orthotropic(o) => o.beam_modulus(plane),
        }
    }

    /// The spacings that meet `tolerance` on the peak load by the module's rule, for this
    /// config's arms and cohesive parameters (mode II's too when both arms are modelled).
    pub fn tolerance_spacing(&self, tolerance: f64) -> ToleranceSpacing {
        let h = self.specimen.arm_thickness_mm;
        let e_prime = self.plane_modulus();
        let p = self.cohesive_params();
        let mut l_cz = process_zone_length(e_prime, h, p.g_ic, p.tau_i);
        if self.is_two_arm() {
            l_cz = l_cz.min(process_zone_length(e_prime, h, p.g_iic, p.tau_ii));
        }
        let scale = (REFERENCE_TOLERANCE / tolerance).powf(1.0 / SQUARE_PEAK_ORDER);
        let dx = (h / (ARM_PARTICLES * scale))
            .min(l_cz / (PROCESS_ZONE_PARTICLES * scale))
            .min(0.5 * h);
        ToleranceSpacing {
            adherend_mm: dx,
            cohesive_mm: dx / TRACTION_POINTS_PER_PARTICLE,
            process_zone_mm: l_cz,
        }
    }

    /// This config with the spacings that `tolerance` asks for ([`Self::tolerance_spacing`]):
    /// square adherend particles with no separate crack-path dx, the traction points at a
    /// quarter of it; the tolerance is kept for the a-posteriori check.
    pub fn with_tolerance_spacing(&self, tolerance: f64) -> Self {
        let s = self.tolerance_spacing(tolerance);
        let mut cfg = self.clone();
        let d = &mut cfg.discretization;
        d.adherend = [s.adherend_mm; 2];
        d.crack_path_dx = None;
        d.cohesive = s.cohesive_mm;
        d.cohesive_nodes = None;
        d.cohesive_coarse = None;
        d.tolerance = Some(tolerance);
        d.spacing_from_tolerance = true;
        cfg
    }

    /// Whether the spacings were chosen from the tolerance and the current cohesive
    /// parameters ask for finer ones than the config has (by more than 5 %): a fit whose
    /// parameters moved the process zone out of what its discretization resolves.
    pub fn needs_finer_spacing(&self) -> bool {
        let d = &self.discretization;
        match (d.spacing_from_tolerance, d.tolerance) {
            (true, Some(tol)) => self.tolerance_spacing(tol).adherend_mm < d.adherend[0] / 1.05,
            _ => false,
        }
    }

    /// The coarser level of the a-posteriori check: every spacing × [`COARSE_RATIO`]
    /// ([`Self::spacings_scaled`]).
    pub fn coarser_level(&self) -> Self {
        self.spacings_scaled(COARSE_RATIO)
    }

    /// This config with every spacing (adherend, crack path, cohesive, adhesive layer) × `r`:
    /// coarser for r > 1 (dy at most h/2, the layer's dy at most half its thickness), finer
    /// for r < 1.
    pub fn spacings_scaled(&self, r: f64) -> Self {
        let mut cfg = self.clone();
        let h = cfg.specimen.arm_thickness_mm;
        let d = &mut cfg.discretization;
        d.adherend = [r * d.adherend[0], (r * d.adherend[1]).min(0.5 * h)];
        d.crack_path_dx = d.crack_path_dx.map(|v| r * v);
        d.cohesive *= r;
        d.cohesive_coarse = d.cohesive_coarse.map(|v| r * v);
        d.cohesive_nodes = d.cohesive_nodes.map(|v| r * v);
        if let Some(a) = &mut cfg.adhesive {
            a.spacing = [r * a.spacing[0], (r * a.spacing[1]).min(0.5 * a.thickness_mm)];
        }
        cfg
    }
}

/// Reads a DCB config from TOML text: with `[discretization] tolerance` and no `adherend`
/// (or no `cohesive`), the missing spacings come from the tolerance
/// ([`DcbConfig::tolerance_spacing`]); spacings given explicitly are kept.
///
/// # Errors
/// The TOML parser's message, or a message naming `discretization.adherend` and
/// `discretization.tolerance` when neither is given.
pub fn parse_dcb_config(text: &str) -> Result<DcbConfig, String> {
    let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| e.to_string())?;
    let missing = match table.get("discretization").and_then(|d| d.as_table()) {
        Some(d) => {
            let tolerance = d.get("tolerance").and_then(toml::Value::as_float);
            let absent = |key| !d.contains_key(key);
            match (tolerance, absent("adherend"), absent("cohesive")) {
                (_, false, false) => None,
                (Some(t), adherend, cohesive) => Some((t, adherend, cohesive)),
                (None, _, _) => {
                    return Err(
                        "[discretization]: give the spacings `adherend = [dx, dy]` and `cohesive = dxc` \
                                [mm], or `tolerance = 1e-3` (the relative peak-load error they are chosen for)"
                            .into(),
                    )
                }
            }
        }
        None => None,
    };
    if let Some((tolerance, adherend, cohesive)) = missing {
        check_tolerance(tolerance, "discretization.tolerance").map_err(|e| e.to_string())?;
        // provisional spacings, so that the rest of the config can be read and checked; they
        // are replaced below by the ones the tolerance asks for
        let d = table
            .get_mut("discretization")
            .and_then(|d| d.as_table_mut())
            .expect("checked above");
        if adherend {
            d.insert("adherend".into(), toml::Value::Array(vec![1.0.into(), 1.0.into()]));
        }
        if cohesive {
            d.insert("cohesive".into(), 1.0.into());
        }
        let cfg: DcbConfig = table.try_into().map_err(|e: toml::de::Error| e.to_string())?;
        let chosen = cfg.with_tolerance_spacing(tolerance).discretization;
        let mut resolved = cfg;
        let (d, c) = (&mut resolved.discretization, &chosen);
        if adherend {
            d.adherend = c.adherend;
            d.crack_path_dx = None;
        }
        if cohesive {
            d.cohesive = c.cohesive;
        }
        d.spacing_from_tolerance = adherend && cohesive;
        return Ok(resolved);
    }
    table.try_into().map_err(|e: toml::de::Error| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> &'static str {
        include_str!("../../configs/paper_mode1_a50.toml")
    }

    /// The paper specimen's config text with its spacings replaced by `tolerance = …`.
    fn with_tolerance(text: &str, tolerance: &str) -> String {
        let out: Vec<&str> = text
            .lines()
            .filter(|l| !l.starts_with("adherend =") && !l.starts_with("cohesive ="))
            .collect();
        out.join("\n").replace(
            "[discretization]",
            &format!("[discretization]\ntolerance = {tolerance}"),
        )
    }

    #[test]
    fn the_reference_tolerance_gives_the_measured_particles_of_the_paper_specimen() {
        // h = 12.7: 12.7 particles across the arm at 1e-3, i.e. the shipped (1, 1, 0.25)
        let cfg = parse_dcb_config(&with_tolerance(paper(), "1e-3")).unwrap();
        let d = cfg.discretization;
        assert!(
            (d.adherend[0] - 1.0).abs() < 1e-12 && (d.adherend[1] - 1.0).abs() < 1e-12,
            "{d:?}"
        );
        assert!((d.cohesive - 0.25).abs() < 1e-12);
        assert!(d.spacing_from_tolerance && d.crack_path_dx.is_none());
        cfg.validate().unwrap();
        // a tenth of the tolerance: 10^{1/3} more particles in each direction
        let fine = parse_dcb_config(&with_tolerance(paper(), "1e-4")).unwrap();
        let ratio = cfg.discretization.adherend[0] / fine.discretization.adherend[0];
        assert!((ratio - 10f64.powf(1.0 / 3.0)).abs() < 1e-12, "{ratio}");
    }

    #[test]
    fn a_short_process_zone_takes_over_from_the_arm_thickness() {
        let cfg: DcbConfig = toml::from_str(paper()).unwrap();
        let base = cfg.tolerance_spacing(1e-3);
        // l_cz = (E′h³G/τ²)^¼: 27.3 mm at τ = 11.6; τ × 16 shortens it by 4 to 6.8 mm < 10 dx
        let mut strong = cfg.clone();
        strong.cohesive.tau_mpa *= 16.0;
        let s = strong.tolerance_spacing(1e-3);
        assert!((base.process_zone_mm / s.process_zone_mm - 4.0).abs() < 1e-12);
        assert!((s.adherend_mm - s.process_zone_mm / 10.0).abs() < 1e-12, "{s:?}");
        assert!(s.adherend_mm < base.adherend_mm);
    }

    #[test]
    fn explicit_spacings_override_the_tolerance_and_neither_is_an_error() {
        let both = paper().replace("[discretization]", "[discretization]\ntolerance = 1e-4");
        let cfg = parse_dcb_config(&both).unwrap();
        let plain: DcbConfig = toml::from_str(paper()).unwrap();
        assert_eq!(cfg.discretization.adherend, plain.discretization.adherend);
        assert_eq!(cfg.discretization.tolerance, Some(1e-4));
        assert!(!cfg.discretization.spacing_from_tolerance);
        let neither: String = paper()
            .lines()
            .filter(|l| !l.starts_with("adherend =") && !l.starts_with("cohesive ="))
            .collect::<Vec<_>>()
            .join("\n");
        let e = parse_dcb_config(&neither).unwrap_err();
        assert!(e.contains("adherend") && e.contains("tolerance"), "{e}");
        for bad in ["0.0", "0.5", "-1e-3"] {
            let e = parse_dcb_config(&with_tolerance(paper(), bad)).unwrap_err();
            assert!(
                e.contains("discretization.tolerance") && e.contains("1e-5"),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn the_coarser_level_scales_every_spacing_and_keeps_three_rows() {
        let cfg: DcbConfig = toml::from_str(paper()).unwrap();
        let c = cfg.coarser_level();
        assert_eq!(c.discretization.adherend, [1.5, 1.5]);
        assert!((c.discretization.cohesive - 0.375).abs() < 1e-12);
        let mut thin = cfg.clone();
        thin.discretization.adherend = [5.0, 5.0];
        assert_eq!(thin.coarser_level().discretization.adherend[1], 0.5 * 12.7);
    }

    #[test]
    fn fitted_parameters_that_shorten_the_process_zone_ask_for_finer_particles() {
        let cfg = parse_dcb_config(&with_tolerance(paper(), "1e-3")).unwrap();
        assert!(!cfg.needs_finer_spacing());
        let mut moved = cfg.clone();
        moved.cohesive.tau_mpa *= 4.0; // l_cz 27.3 → 13.7 mm: 10 particles need dx ≤ 1.37, not yet
        assert!(!moved.needs_finer_spacing());
        moved.cohesive.tau_mpa *= 2.5; // l_cz 8.6 mm: dx ≤ 0.86 < 1/1.05
        assert!(moved.needs_finer_spacing());
        // explicit spacings are the user's: never refined behind their back
        let mut explicit: DcbConfig = toml::from_str(paper()).unwrap();
        explicit.discretization.tolerance = Some(1e-3);
        explicit.cohesive.tau_mpa *= 8.0;
        assert!(!explicit.needs_finer_spacing());
    }
}
