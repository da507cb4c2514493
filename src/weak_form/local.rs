//! Integration of the local weak form of one particle (the two rows of A.32).
use std::time::Instant;

use super::{ComponentBc, ElasticModel, TestFunction};
use crate::basis::PointShape;
use crate::error::BulkError;
use crate::geometry::Edge;

/// Per-thread scratch space, sized for the number of particles once.
pub(crate) struct LocalWorkspace {
    pub(crate) shape: PointShape,
    slot: Vec<u32>,
    blocks: Vec<(usize, [[f64; 2]; 2])>,
    breaks: Vec<f64>,
}

impl LocalWorkspace {
    pub(crate) fn new(n_particles: usize) -> Self {
        Self {
            shape: PointShape::default(),
            slot: vec![0; n_particles],
            blocks: Vec::new(),
            breaks: Vec::new(),
        }
    }

    fn block(&mut self, j: usize) -> &mut [[f64; 2]; 2] {
        let k = match self.slot[j] {
            0 => {
                self.blocks.push((j, [[0.0; 2]; 2]));
                self.slot[j] = self.blocks.len() as u32;
                self.blocks.len() - 1
            }
            s => s as usize - 1,
        };
        &mut self.blocks[k].1
    }
}

/// The two rows of particle I: 2×2 blocks per column particle J, and the right-hand side.
pub(crate) struct LocalRow {
    pub(crate) blocks: Vec<(usize, [[f64; 2]; 2])>,
    pub(crate) rhs: [f64; 2],
    pub(crate) cpu_seconds_basis: f64,
    /// Smallest reciprocal condition number of the moment matrices evaluated for the row.
    pub(crate) moment_rcond_min: f64,
}

/// Splits [a, b] at the breaks strictly inside it, into `out` as consecutive bounds.
fn split(out: &mut Vec<f64>, a: f64, b: f64, breaks: impl Iterator<Item = f64>) {
    out.clear();
    out.push(a);
    let tol = 1e-12 * (b - a).abs().max(1.0);
    out.extend(breaks.filter(|&y| y > a + tol && y < b - tol));
    out.push(b);
    out.sort_by(f64::total_cmp);
}

/// D B for a 3×3 D and a 3×2 B.
#[inline]
fn d_times_b(d: &[[f64; 3]; 3], b: &[[f64; 2]; 3]) -> [[f64; 2]; 3] {
    let mut s = [[0.0; 2]; 3];
    for r in 0..3 {
        for c in 0..2 {
            s[r][c] = d[r][0] * b[0][c] + d[r][1] * b[1][c] + d[r][2] * b[2][c];
        }
    }
    s
}

/// Traction rows N (D B) for outward normal n: t₁ = n₁σ₁₁ + n₂σ₁₂, t₂ = n₂σ₂₂ + n₁σ₁₂.
#[inline]
pub(crate) fn traction_rows(n: [f64; 2], s: &[[f64; 2]; 3]) -> [[f64; 2]; 2] {
    let mut t = [[0.0; 2]; 2];
    for c in 0..2 {
        t[0][c] = n[0] * s[0][c] + n[1] * s[2][c];
        t[1][c] = n[1] * s[1][c] + n[0] * s[2][c];
    }
    t
}

pub(crate) fn integrate_particle(
    model: &ElasticModel,
    ws: &mut LocalWorkspace,
    i: usize,
) -> Result<LocalRow, BulkError> {
    let spec = &model.spec;
    let body = &spec.body;
    let p = &spec.particles;
    let plane = spec.params.plane;
    let (c, h) = (p.positions[i], p.spacings[i]);
    let beta = spec.params.subdomain_factor;
    let test = TestFunction {
        centre: c,
        half: [beta * h[0], beta * h[1]],
    };
    let ([x0, x1], [y0, y1]) = (body.x_range(), body.y_range());
    let rx = [(c[0] - test.half[0]).max(x0), (c[0] + test.half[0]).min(x1)];
    let ry = [(c[1] - test.half[1]).max(y0), (c[1] + test.half[1]).min(y1)];
    let basis_error = |source| BulkError::Basis { particle: i, source };
    let mut rhs = [0.0; 2];
    let mut cpu_basis = 0.0;
    let mut rcond_min = f64::INFINITY;

    // Volume term ∫ (L W)ᵀ D B_J dΩ and body force, split at material interfaces.
    split(&mut ws.breaks, ry[0], ry[1], body.interfaces());
    for piece in 0..ws.breaks.len() - 1 {
        let py = [ws.breaks[piece], ws.breaks[piece + 1]];
        let d = body.layers()[body.layer_at(0.5 * (py[0] + py[1]))]
            .material
            .d_matrix(plane);
        for (xq, wq) in model.rule.on_rectangle(rx, py) {
            let (w, wx, wy) = test.eval(xq);
            let t = Instant::now();
            model.approx.shape_into(&mut ws.shape, xq).map_err(basis_error)?;
            rcond_min = rcond_min.min(ws.shape.moment_rcond());
            cpu_basis += t.elapsed().as_secs_f64();
            for k in 0..ws.shape.ids.len() {
                let s = d_times_b(&d, &ws.shape.b[k]);
                let blk = ws.block(ws.shape.ids[k]);
                for col in 0..2 {
                    blk[0][col] += wq * (wx * s[0][col] + wy * s[2][col]);
                    blk[1][col] += wq * (wy * s[1][col] + wx * s[2][col]);
                }
            }
            if let Some(b) = &spec.body_force {
                let f = b(xq);
                rhs[0] += wq * w * f[0];
                rhs[1] += wq * w * f[1];
            }
        }
    }

    // Boundary terms where the subdomain meets an edge of the body.
    for edge in Edge::ALL {
        let (line, _) = body.edge_line(edge);
        let (touches, interval) = match edge {
            Edge::Left => (c[0] - test.half[0] <= x0, ry),
            Edge::Right => (c[0] + test.half[0] >= x1, ry),
            Edge::Bottom => (c[1] - test.half[1] <= y0, rx),
            Edge::Top => (c[1] + test.half[1] >= y1, rx),
        };
        if !touches {
            continue;
        }
        let n = edge.normal();
        let interfaces = body.interfaces().filter(|_| !edge.is_horizontal());
        let condition_ends = spec
            .boundary
            .iter()
            .filter(|bc| bc.edge == edge)
            .flat_map(|bc| bc.range);
        split(
            &mut ws.breaks,
            interval[0],
            interval[1],
            interfaces.chain(condition_ends),
        );
        for piece in 0..ws.breaks.len() - 1 {
            let (a, b) = (ws.breaks[piece], ws.breaks[piece + 1]);
            let mid = 0.5 * (a + b);
            let Some(bc) = spec
                .boundary
                .iter()
                .find(|bc| bc.edge == edge && bc.range[0] <= mid && mid <= bc.range[1])
            else {
                continue; // traction-free
            };
            let at = |s: f64| {
                if edge.is_horizontal() {
                    [s, line]
                } else {
                    [line, s]
                }
            };
            let d = body.layers()[body.layer_at(at(mid)[1])].material.d_matrix(plane);
            for (sq, wq) in model.rule.on_interval(a, b) {
                let xq = at(sq);
                let (w, _, _) = test.eval(xq);
                if w == 0.0 {
                    continue;
                }
                let essential = bc
                    .components
                    .iter()
                    .any(|cb| matches!(cb, ComponentBc::Displacement(_)));
                if essential {
                    let t = Instant::now();
                    model.approx.shape_into(&mut ws.shape, xq).map_err(basis_error)?;
                    rcond_min = rcond_min.min(ws.shape.moment_rcond());
                    cpu_basis += t.elapsed().as_secs_f64();
                }
                for (comp, cb) in bc.components.iter().enumerate() {
                    match cb {
                        ComponentBc::Traction(tbar) => rhs[comp] += wq * w * tbar(xq),
                        ComponentBc::Displacement(ubar) => {
                            rhs[comp] += wq * w * model.penalty * ubar(xq);
                            for k in 0..ws.shape.ids.len() {
                                let tr = traction_rows(n, &d_times_b(&d, &ws.shape.b[k]));
                                let nk = ws.shape.n[k];
                                let blk = ws.block(ws.shape.ids[k]);
                                for col in 0..2 {
                                    blk[comp][col] += wq * w * (model.penalty * nk[comp][col] - tr[comp][col]);
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    let blocks = std::mem::take(&mut ws.blocks);
    for (j, _) in &blocks {
        ws.slot[*j] = 0;
    }
    Ok(LocalRow {
        blocks,
        rhs,
        cpu_seconds_basis: cpu_basis,
        moment_rcond_min: rcond_min,
    })
}
