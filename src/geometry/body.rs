//! A rectangular body made of horizontal material layers.
use crate::error::InputError;
use crate::material::Material;

/// One horizontal layer of a body, from `y_bottom` to `y_top` \[mm\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layer {
    /// Lower bound x₂ \[mm\].
    pub y_bottom: f64,
    /// Upper bound x₂ \[mm\].
    pub y_top: f64,
    /// Material of the layer.
    pub material: Material,
}

/// An edge of the rectangular body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Edge {
    /// x₂ = y₀, outward normal (0, −1).
    Bottom,
    /// x₁ = x₁_max, outward normal (1, 0).
    Right,
    /// x₂ = y₁, outward normal (0, 1).
    Top,
    /// x₁ = x₀, outward normal (−1, 0).
    Left,
}

impl Edge {
    /// All four edges.
    pub const ALL: [Edge; 4] = [Edge::Bottom, Edge::Right, Edge::Top, Edge::Left];

    /// Outward unit normal.
    pub fn normal(self) -> [f64; 2] {
        match self {
            Edge::Bottom => [0.0, -1.0],
            Edge::Right => [1.0, 0.0],
            Edge::Top => [0.0, 1.0],
            Edge::Left => [-1.0, 0.0],
        }
    }

    /// Whether the edge runs along x₁ (bottom, top) rather than along x₂.
    pub fn is_horizontal(self) -> bool {
        matches!(self, Edge::Bottom | Edge::Top)
    }
}

/// Rectangular body [x₀, x₁] × [y₀, y₁] made of horizontal layers, bottom to top.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    x_range: [f64; 2],
    layers: Vec<Layer>,
}

impl Body {
    /// A homogeneous rectangle.
    pub fn rectangle(x_range: [f64; 2], y_range: [f64; 2], material: impl Into<Material>) -> Result<Self, InputError> {
        Self::layered(
            x_range,
            vec![Layer {
                y_bottom: y_range[0],
                y_top: y_range[1],
                material: material.into(),
            }],
        )
    }

    /// A layered rectangle; layers must be contiguous and listed bottom to top.
    pub fn layered(x_range: [f64; 2], layers: Vec<Layer>) -> Result<Self, InputError> {
        InputError::require(x_range[1] > x_range[0], "x_range", "x₀ < x₁", format!("{x_range:?}"))?;
        InputError::require(!layers.is_empty(), "layers", "at least one layer", 0)?;
        for (k, l) in layers.iter().enumerate() {
            l.material.validate()?;
            InputError::require(l.y_top > l.y_bottom, "layers", "y_bottom < y_top in every layer", k)?;
            if k > 0 {
                let gap = (l.y_bottom - layers[k - 1].y_top).abs();
                InputError::require(
                    gap <= 1e-12 * (1.0 + l.y_bottom.abs()),
                    "layers",
                    "contiguous layers, bottom to top",
                    k,
                )?;
            }
        }
        Ok(Self { x_range, layers })
    }

    /// [x₀, x₁] \[mm\].
    pub fn x_range(&self) -> [f64; 2] {
        self.x_range
    }

    /// [y₀, y₁] \[mm\].
    pub fn y_range(&self) -> [f64; 2] {
        [self.layers[0].y_bottom, self.layers[self.layers.len() - 1].y_top]
    }

    /// The layers, bottom to top.
    pub fn layers(&self) -> &[Layer] {
        &self.layers
    }

    /// x₂ of the interfaces between consecutive layers, bottom to top.
    pub fn interfaces(&self) -> impl Iterator<Item = f64> + '_ {
        self.layers.windows(2).map(|w| w[0].y_top)
    }

    /// Index of the layer containing x₂ = `y`; a point on an interface belongs to the upper layer.
    pub fn layer_at(&self, y: f64) -> usize {
        self.layers.iter().rposition(|l| y >= l.y_bottom).unwrap_or(0)
    }

    /// Whether `x` lies in the closed rectangle, up to a relative tolerance.
    pub fn contains(&self, x: [f64; 2]) -> bool {
        let [y0, y1] = self.y_range();
        let tol = 1e-10 * (self.x_range[1] - self.x_range[0]).max(y1 - y0);
        x[0] >= self.x_range[0] - tol && x[0] <= self.x_range[1] + tol && x[1] >= y0 - tol && x[1] <= y1 + tol
    }

    /// Largest Young's modulus of the layers \[MPa\] (of an orthotropic layer, max(E₁, E₂)).
    pub fn max_modulus(&self) -> f64 {
        self.layers.iter().map(|l| l.material.max_modulus()).fold(0.0, f64::max)
    }

    /// The coordinate of an edge line (x₂ for horizontal edges, x₁ for vertical ones) and
    /// the range along it.
    pub fn edge_line(&self, edge: Edge) -> (f64, [f64; 2]) {
        let [y0, y1] = self.y_range();
        match edge {
            Edge::Bottom => (y0, self.x_range),
            Edge::Top => (y1, self.x_range),
            Edge::Left => (self.x_range[0], [y0, y1]),
            Edge::Right => (self.x_range[1], [y0, y1]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Elastic;

    fn mat() -> Material {
        Elastic::new(1.0, 0.3).unwrap().into()
    }

    #[test]
    fn rejects_gaps_and_empty_ranges() {
        assert!(Body::rectangle([1.0, 1.0], [0.0, 1.0], mat()).is_err());
        let gap = vec![
            Layer {
                y_bottom: 0.0,
                y_top: 1.0,
                material: mat(),
            },
            Layer {
                y_bottom: 1.1,
                y_top: 2.0,
                material: mat(),
            },
        ];
        assert!(Body::layered([0.0, 1.0], gap).is_err());
        assert!(Body::layered([0.0, 1.0], vec![]).is_err());
    }

    #[test]
    fn layer_lookup_puts_interface_points_above() {
        let b = Body::layered(
            [0.0, 1.0],
            vec![
                Layer {
                    y_bottom: -1.0,
                    y_top: 0.0,
                    material: mat(),
                },
                Layer {
                    y_bottom: 0.0,
                    y_top: 1.0,
                    material: mat(),
                },
            ],
        )
        .unwrap();
        assert_eq!(b.layer_at(-0.5), 0);
        assert_eq!(b.layer_at(0.0), 1);
        assert_eq!(b.layer_at(0.7), 1);
        assert_eq!(b.interfaces().collect::<Vec<_>>(), vec![0.0]);
    }
}
