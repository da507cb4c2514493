//! The cohesive line: quadrature points on Γc and the coupling operators Φ and C = PᵀW.
use crate::basis::PointShape;
use crate::error::{BulkError, InputError};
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

/// A horizontal cohesive line x₂ = `y`, bonded between the first and last of its `nodes`.
///
/// ```text
/// nodes ξ_i (unknowns: separation v_i, graded)        v(x) = Σ ψ_i(x) v_i   (linear hats)
/// sub-points x_q: each node segment cut into `sub_segments` pieces, `points_per_segment` Gauss points each
/// the bulk receives the tractions at the sub-points through the test functions:
///     ∫Γc W^I τ dΓ ≈ Σ_q w_q W^I(x_q) τ(v(x_q))                (A.29, A.32)
/// ```
/// The number of unknowns is set by the node spacing (what the bulk particles can resolve),
/// the accuracy of the traction integral by the sub-segment length dxc.
#[derive(Clone, Debug)]
pub struct CohesiveLine {
    /// x₂ of the line \[mm\].
    pub y: f64,
    /// Node positions along x₁ \[mm\], increasing; the bonded part is [first, last].
    pub nodes: Vec<f64>,
    /// Pieces per node segment for the traction integral (node spacing / dxc).
    /// Requirement: 1 ≤ n ≤ 1000.
    pub sub_segments: usize,
    /// Gauss points per sub-segment. Requirement: 1 ≤ n ≤ 4.
    pub points_per_segment: usize,
    /// Bodies joined.
    pub coupling: Coupling,
}

/// One traction sub-point: position, weight, and the node segment it lies in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SubPoint {
    pub(crate) x: f64,
    pub(crate) w: f64,
    /// Left node of its segment.
    pub(crate) node: usize,
    /// ψ of the left and right nodes at x.
    pub(crate) psi: [f64; 2],
}

/// Nodes, sub-points and the sparse coupling operators, in global dofs (bodies
/// concatenated). Unknown i = node·nc + c, c = 0 normal, 1 shear.
pub(crate) struct LineOperators {
    pub(crate) sub: Vec<SubPoint>,
    pub(crate) nc: usize,
    /// Φ rows: v_i = Σ φ u_dof, per node unknown.
    pub(crate) phi: Vec<Vec<(usize, f64)>>,
    /// Columns of C per sub-point unknown (q·nc + c): the bulk right-hand side gets −Σ C τ.
    pub(crate) c: Vec<Vec<(usize, f64)>>,
}

impl CohesiveLine {
    /// The traction sub-points of the line.
    pub(crate) fn sub_points(&self) -> Result<Vec<SubPoint>, InputError> {
        InputError::require(
            self.nodes.len() >= 2,
            "cohesive line",
            "at least two nodes",
            self.nodes.len(),
        )?;
        InputError::require(
            self.nodes.windows(2).all(|w| w[1] > w[0]),
            "cohesive line",
            "increasing nodes",
            "",
        )?;
        InputError::require(
            (1..=1000).contains(&self.sub_segments),
            "cohesive sub_segments",
            "1 ≤ n ≤ 1000",
            self.sub_segments,
        )?;
        InputError::require(
            (1..=4).contains(&self.points_per_segment),
            "points_per_segment",
            "1 ≤ n ≤ 4",
            self.points_per_segment,
        )?;
        let rule = GaussRule::new(self.points_per_segment)?;
        let mut out = Vec::new();
        for (node, w) in self.nodes.windows(2).enumerate() {
            let len = w[1] - w[0];
            let pieces = self.sub_segments;
            for k in 0..pieces {
                let (a, b) = (
                    w[0] + len * k as f64 / pieces as f64,
                    w[0] + len * (k + 1) as f64 / pieces as f64,
                );
                for (x, wq) in rule.on_interval(a, b) {
                    let t = (x - w[0]) / len;
                    out.push(SubPoint {
                        x,
                        w: wq,
                        node,
                        psi: [1.0 - t, t],
                    });
                }
            }
        }
        Ok(out)
    }

    pub(crate) fn operators(&self, bodies: &[ElasticModel], offsets: &[usize]) -> Result<LineOperators, BulkError> {
        let sub = self.sub_points()?;
        let nc = self.coupling.components();
        let n_nodes = self.nodes.len();
        let mut phi = vec![Vec::new(); n_nodes * nc];
        let mut c = vec![Vec::new(); sub.len() * nc];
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
            for (g, &x) in self.nodes.iter().enumerate() {
                let xg = [x, self.y];
                model.approximation().shape_into(&mut ws, xg).map_err(BulkError::Post)?;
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
                }
            }
            for (q, sp) in sub.iter().enumerate() {
                let xq = [sp.x, self.y];
                model.approximation().shape_into(&mut ws, xq).map_err(BulkError::Post)?;
                for &j in &ws.ids {
                    let h = spec.particles.spacings[j];
                    let test = TestFunction {
                        centre: spec.particles.positions[j],
                        half: [beta * h[0], beta * h[1]],
                    };
                    let wi = test.eval(xq).0;
                    if wi != 0.0 {
                        for comp in 0..nc {
                            let row = if comp == 0 { 1 } else { 0 };
                            c[q * nc + comp].push((off + 2 * j + row, sign * sp.w * wi));
                        }
                    }
                }
            }
        }
        Ok(LineOperators { sub, nc, phi, c })
    }
}
