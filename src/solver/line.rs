//! The cohesive line: quadrature points on Γc and the coupling operators Φ and C = PᵀW.
use crate::basis::PointShape;
use crate::error::{InputError, SolveError};
use crate::quadrature::GaussRule;
use crate::weak_form::{ElasticModel, TestFunction};

/// Which bodies a horizontal cohesive line joins (the line is the bottom edge of the upper
/// body and, for two bodies, the top edge of the lower one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coupling {
    /// Pure mode I by symmetry: the upper arm above the symmetry plane, its mirror image
    /// below; δn = 2 u₂, δs = 0 (one unknown per point).
    Mirror {
        /// Index of the upper body.
        body: usize,
    },
    /// A body bonded to a clamped rigid base: δn = u₂, δs = u₁.
    RigidBase {
        /// Index of the body.
        body: usize,
    },
    /// Two bodies: δ = u(upper) − u(lower) at the same point.
    TwoBodies {
        /// Upper body.
        upper: usize,
        /// Lower body.
        lower: usize,
    },
}

impl Coupling {
    /// Separation components per point: 1 (normal) for the mirror, else 2 (normal, shear).
    pub fn components(&self) -> usize {
        match self {
            Coupling::Mirror { .. } => 1,
            _ => 2,
        }
    }

    /// (body, sign, scale) of each side: δ = Σ sign·scale·u_side.
    fn sides(&self) -> Vec<(usize, f64, f64)> {
        match *self {
            Coupling::Mirror { body } => vec![(body, 1.0, 2.0)],
            Coupling::RigidBase { body } => vec![(body, 1.0, 1.0)],
            Coupling::TwoBodies { upper, lower } => vec![(upper, 1.0, 1.0), (lower, -1.0, 1.0)],
        }
    }
}

/// A horizontal cohesive line x₂ = `y` over the bonded breakpoints `breaks` (segment ends,
/// increasing), integrated with `points_per_segment` Gauss points per segment.
#[derive(Clone, Debug)]
pub struct CohesiveLine {
    /// x₂ of the line [mm].
    pub y: f64,
    /// Segment ends along x₁ [mm], increasing (graded: fine along the crack path).
    pub breaks: Vec<f64>,
    /// Gauss points per segment. Requirement: 1 ≤ n ≤ 4.
    pub points_per_segment: usize,
    /// Bodies joined.
    pub coupling: Coupling,
}

/// Quadrature points of the line and the sparse coupling operators, in global dofs
/// (bodies concatenated). Unknown i = g·nc + c, c = 0 normal, 1 shear.
pub(crate) struct LineOperators {
    pub(crate) x: Vec<f64>,
    pub(crate) w: Vec<f64>,
    pub(crate) nc: usize,
    /// Φ rows: δ_i = Σ φ u_dof.
    pub(crate) phi: Vec<Vec<(usize, f64)>>,
    /// Columns of C: the bulk right-hand side gets −Σ_i C_i τ_i.
    pub(crate) c: Vec<Vec<(usize, f64)>>,
}

impl CohesiveLine {
    /// Quadrature points (x₁, weight) of the line.
    pub fn points(&self) -> Result<Vec<(f64, f64)>, InputError> {
        InputError::require(
            self.breaks.len() >= 2,
            "cohesive line",
            "at least one segment",
            self.breaks.len(),
        )?;
        InputError::require(
            self.breaks.windows(2).all(|w| w[1] > w[0]),
            "cohesive line",
            "increasing segment ends",
            "",
        )?;
        InputError::require(
            (1..=4).contains(&self.points_per_segment),
            "points_per_segment",
            "1 ≤ n ≤ 4",
            self.points_per_segment,
        )?;
        let rule = GaussRule::new(self.points_per_segment)?;
        Ok(self
            .breaks
            .windows(2)
            .flat_map(|w| rule.on_interval(w[0], w[1]).collect::<Vec<_>>())
            .collect())
    }

    pub(crate) fn operators(&self, bodies: &[ElasticModel], offsets: &[usize]) -> Result<LineOperators, SolveError> {
        let pts = self.points()?;
        let nc = self.coupling.components();
        let mut phi = vec![Vec::new(); pts.len() * nc];
        let mut c = vec![Vec::new(); pts.len() * nc];
        let mut ws = PointShape::default();
        for (body, sign, scale) in self.coupling.sides() {
            let model = bodies.get(body).ok_or(InputError::Requirement {
                field: "coupling",
                requirement: "body indices of existing bodies",
                value: body.to_string(),
            })?;
            let spec = model.spec();
            let off = offsets[body];
            let beta = spec.params.subdomain_factor;
            for (g, &(x, w)) in pts.iter().enumerate() {
                let xg = [x, self.y];
                model
                    .approximation()
                    .shape_into(&mut ws, xg)
                    .map_err(SolveError::Post)?;
                for (k, &j) in ws.ids.iter().enumerate() {
                    let n = ws.n[k];
                    // c = 0: normal δn from u₂ (row 1); c = 1: shear δs from u₁ (row 0)
                    for comp in 0..nc {
                        let row = if comp == 0 { 1 } else { 0 };
                        for col in 0..2 {
                            let v = sign * scale * n[row][col];
                            if v != 0.0 {
                                phi[g * nc + comp].push((off + 2 * j + col, v));
                            }
                        }
                    }
                    let h = spec.particles.spacings[j];
                    let test = TestFunction {
                        centre: spec.particles.positions[j],
                        half: [beta * h[0], beta * h[1]],
                    };
                    let wi = test.eval(xg).0;
                    if wi != 0.0 {
                        for comp in 0..nc {
                            let row = if comp == 0 { 1 } else { 0 };
                            c[g * nc + comp].push((off + 2 * j + row, sign * w * wi));
                        }
                    }
                }
            }
        }
        Ok(LineOperators {
            x: pts.iter().map(|p| p.0).collect(),
            w: pts.iter().map(|p| p.1).collect(),
            nc,
            phi,
            c,
        })
    }
}
