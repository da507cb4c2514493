//! Multi-start refinement: a space-filling screen of the given ranges, and the choice of
//! the refinement's further starts among its points and the design points.
//!
//! The sequential designs of §5.1 follow one basin of Y: each design recentres on its best
//! point, and the refinement descends from the last surface's minimum. Over three or more
//! factors of a trilinear law Y has several minima, and which one the designs reach depends
//! on the ranges (measured on the Hartlen records, docs/composites.md: a joint fit over
//! g_tip 0.25–0.5 ended at Y 0.0520, over 0.3–0.55 at 0.0441; DCB-09 reached 0.0144 with
//! three factors and 0.0255 with a fourth). With `starts = N > 1`:
//!
//! ```text
//! screen   x_i = 2 h(i) − 1,  i = 1 … SCREEN_RUNS_PER_FACTOR · k   (Halton, bases 2, 3, 5, 7, 11;
//!          coded ±1 of the given ranges, each factor on its own scale)
//! pool     the screen's runs and every design point, by Y at the fit's λ (failed runs left out)
//! starts   the surface optimum, then greedily the N − 1 pooled points of lowest Y that lie at
//!          least MIN_START_DISTANCE (Euclidean, coded in the given ranges) from every start
//!          chosen before and inside the refinement's search box
//! refined  a Gauss–Newton refinement from each start (in parallel); the optimum is the one of
//!          lowest Y (priors are refused with several starts: each refinement weighs them by
//!          the Y at its own start, so their penalized objectives are not comparable)
//! ```
//! The Halton set is deterministic (a rerun and a sweep's other λ read its runs from the
//! cache) and fills the box more evenly than random points: its discrepancy falls as
//! (log M)^k / M. It is a screen, not a design: no surface is fitted to it.
use serde::Serialize;

use super::ParamVector;

/// Screen runs per factor with `starts > 1` (10 k: 30 runs for three factors, 40 for four).
pub const SCREEN_RUNS_PER_FACTOR: usize = 10;

/// Most refinement starts of one fit.
pub const MAX_STARTS: usize = 16;

/// Smallest distance between two starts, coded in the given ranges (a quarter of the
/// range's half-width: closer starts descend into the same basin).
pub const MIN_START_DISTANCE: f64 = 0.5;

/// The first primes: the Halton bases of up to five factors.
const BASES: [u64; 5] = [2, 3, 5, 7, 11];

/// The radical inverse of `i` in `base`: its digits mirrored about the radix point
/// (i = Σ d_j b^j ↦ Σ d_j b^(−j−1)), in [0, 1).
fn radical_inverse(mut i: u64, base: u64) -> f64 {
    let (mut value, mut scale) = (0.0, 1.0 / base as f64);
    while i > 0 {
        value += (i % base) as f64 * scale;
        i /= base;
        scale /= base as f64;
    }
    value
}

/// The screen of the module doc: `count` Halton points over k ≤ 5 coded factors, in [−1, 1)^k.
/// Index 0 (the corner −1) is skipped.
pub fn halton_screen(k: usize, count: usize) -> Vec<Vec<f64>> {
    assert!(
        k <= BASES.len(),
        "the Halton screen has bases for {} factors",
        BASES.len()
    );
    (1..=count as u64)
        .map(|i| BASES[..k].iter().map(|&b| 2.0 * radical_inverse(i, b) - 1.0).collect())
        .collect()
}

/// The indices into `candidates` (coded point, Y) of at most `count` further starts: by
/// ascending Y, each at least `min_distance` from every point of `taken` and from the starts
/// chosen before it; candidates whose Y is not finite are never chosen.
pub fn distinct_best(
    candidates: &[(Vec<f64>, f64)],
    taken: &[Vec<f64>],
    count: usize,
    min_distance: f64,
) -> Vec<usize> {
    let mut order: Vec<usize> = (0..candidates.len()).filter(|&i| candidates[i].1.is_finite()).collect();
    order.sort_by(|&a, &b| candidates[a].1.total_cmp(&candidates[b].1));
    let far = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt() >= min_distance;
    let mut chosen: Vec<usize> = Vec::new();
    for i in order {
        if chosen.len() == count {
            break;
        }
        let x = &candidates[i].0;
        if taken.iter().all(|t| far(x, t)) && chosen.iter().all(|&c| far(x, &candidates[c].0)) {
            chosen.push(i);
        }
    }
    chosen
}

/// One refinement of a multi-start fit.
#[derive(Clone, Debug, Serialize)]
pub struct RefinementStart {
    /// Where it started: "surface optimum" (or "optimum of λ = …", a sweep's warm start;
    /// "centre of the range" for one factor), "point of design d" or "screen point".
    pub from: String,
    /// The start (natural values).
    pub start: ParamVector,
    /// Where its Gauss–Newton iteration ended; None when it failed at its start.
    pub refined: Option<ParamVector>,
    /// Y at `refined`, NaN when it failed.
    pub y: f64,
    /// Whether the iteration converged (false: it ran out of linearizations, or failed).
    pub converged: bool,
    /// The refinement whose optimum the fit reports.
    pub chosen: bool,
}

#[cfg(test)]
mod tests {
    use super::super::stand_in::StandIn;
    use super::super::{fit, CcdKind, Factor, FitOptions, Region, RunCache, Scale, Target, TargetCurve};
    use super::*;
    use crate::par::Par;

    /// A stand-in forward model whose Y has a minimum near every integer u = ln a and the
    /// global one, Y = 0, at (a, b) = (e, 1): P(δ) = A(u) δ − 20 b δ³ over 0…1.5 mm with
    /// A(u) = 100 (1 + 0.3 (1 − cos 2πu) + 0.02 (u − 1)²), which is 100 at u = 1 only.
    fn washboard([a, b]: [f64; 2], d: f64) -> f64 {
        let u = a.ln();
        let stiffness = 100.0 * (1.0 + 0.3 * (1.0 - (2.0 * std::f64::consts::PI * u).cos()) + 0.02 * (u - 1.0).powi(2));
        stiffness * d - 20.0 * b * d.powi(3)
    }

    const WASHBOARD: StandIn = StandIn {
        names: &["a", "b"],
        load: |p, d| washboard([p[0], p[1]], d),
        upper: None,
    };

    /// The designs over u ∈ [−1.4, 1.4] (face-centred: u = −1.4, 0, 1.4) put the surface's
    /// minimum in the basin of u = 0, and the refinement from it ends there, at Y > 0; with
    /// four starts a screen point near u = 1 starts a refinement that ends at the global
    /// minimum, (e, 1) to the refinement's tolerance, and the fit reports it.
    #[test]
    fn a_screen_start_finds_the_basin_the_designs_miss() {
        let exp = TargetCurve::new(
            StandIn::openings()
                .map(|d| (d, washboard([1.0f64.exp(), 1.0], d)))
                .collect(),
        )
        .unwrap();
        let region = Region::from_factors(vec![
            Factor::new("a", [(-1.4f64).exp(), 1.4f64.exp()], Scale::Log),
            Factor::new("b", [0.5, 2.0], Scale::Log),
        ])
        .unwrap();
        let opts = FitOptions {
            kind: CcdKind::FaceCentred,
            uncertainty: false,
            par: Par::Seq,
            ..FitOptions::new(region)
        };
        let targets = [Target {
            model: &WASHBOARD,
            exp: &exp,
        }];
        let run = |starts: usize| {
            fit(
                &targets,
                0.5,
                &FitOptions { starts, ..opts.clone() },
                &RunCache::with_store(None),
                &|| (),
            )
            .unwrap()
        };
        let single = run(1);
        let u = single.refined.params.values[0].ln();
        assert!(
            u.abs() < 0.2 && single.refined.y > 1e-3,
            "one start: u {u}, Y {}",
            single.refined.y
        );
        assert!(single.screen.is_empty() && single.refinement_starts.is_empty());

        let multi = run(4);
        assert_eq!(multi.screen.len(), SCREEN_RUNS_PER_FACTOR * 2);
        assert_eq!(multi.refinement_starts.len(), 4);
        assert_eq!(multi.refinement_starts[0].from, "surface optimum");
        let chosen: Vec<&RefinementStart> = multi.refinement_starts.iter().filter(|s| s.chosen).collect();
        assert_eq!(chosen.len(), 1);
        // the refinement stops when its model promises less than PREDICTED_FLOOR = 1e-5 of Y;
        // A is stationary at u = 1 (A − 100 ≈ 100 · 0.6π² (u − 1)²), so u is determined to
        // about √(Y/6) ≈ 1e-3 there, b (linear in the load) far better
        assert!(multi.refined.y < 1e-4, "{:?}", multi.refinement_starts);
        let [a, b] = [multi.refined.params.values[0], multi.refined.params.values[1]];
        assert!((a.ln() - 1.0).abs() < 0.01 && (b - 1.0).abs() < 1e-3, "a {a}, b {b}");
        assert!(chosen[0].from != "surface optimum" && (chosen[0].y - multi.refined.y).abs() < 1e-12);
        assert!(multi
            .notes
            .iter()
            .any(|n| n.starts_with("multi-start: 4 Gauss–Newton refinements")));
    }

    /// The radical inverse against hand-computed digits: 6 = 110₂ ↦ 0.011₂ = 3/8,
    /// 5 = 12₃ ↦ 0.21₃ = 7/9, 7 = 12₅ ↦ 0.21₅ = 11/25.
    #[test]
    fn the_radical_inverse_mirrors_the_digits() {
        for (i, b, v) in [
            (1, 2, 0.5),
            (2, 2, 0.25),
            (3, 2, 0.75),
            (6, 2, 3.0 / 8.0),
            (1, 3, 1.0 / 3.0),
            (5, 3, 7.0 / 9.0),
            (7, 5, 11.0 / 25.0),
            (0, 7, 0.0),
        ] {
            assert!((radical_inverse(i, b) - v).abs() < 1e-15, "{i} in base {b}");
        }
    }

    /// The screen is stratified: its first b^m points in base b put exactly one point in
    /// each of the b^m equal intervals of that coordinate (the defining property of the van
    /// der Corput sequence, here over indices 1…b^m, which shifts the set by one point and
    /// adds 0's image last); every point lies in [−1, 1).
    #[test]
    fn the_screen_fills_every_stratum_of_each_coordinate() {
        let pts = halton_screen(5, 121);
        for (j, &b) in BASES.iter().enumerate() {
            let strata = b.pow(2) as usize;
            let mut counts = vec![0usize; strata];
            // indices 1…b² − 1 and b² (whose image 1/b³ lies in the stratum of index 0's)
            for p in pts.iter().take(strata) {
                assert!((-1.0..1.0).contains(&p[j]));
                // the points are j/b² exactly, on the strata's lower edges: 1e-9 absorbs the
                // round-off of 2h − 1 and back
                counts[((p[j] + 1.0) / 2.0 * strata as f64 + 1e-9) as usize] += 1;
            }
            assert!(counts.iter().all(|&c| c == 1), "base {b}: {counts:?}");
        }
    }

    /// Starts by ascending Y, the ones near a start already taken or chosen skipped, failed
    /// runs never chosen, at most `count`.
    #[test]
    fn further_starts_are_the_best_distinct_points() {
        let c = |x: f64, y: f64| (vec![x, 0.0], y);
        let candidates = [
            c(0.0, 0.10),      // the lowest Y, but 0.1 from the start taken
            c(0.9, 0.20),      // 0.1 from the first chosen
            c(1.0, 0.15),      // chosen first
            c(-0.9, f64::NAN), // failed
            c(-1.0, 0.30),     // chosen third
            c(-0.45, 0.25),    // chosen second
        ];
        let taken = [vec![0.1, 0.0]];
        assert_eq!(distinct_best(&candidates, &taken, 3, 0.5), [2, 5, 4]);
        assert_eq!(distinct_best(&candidates, &taken, 1, 0.5), [2]);
        assert!(distinct_best(&candidates, &taken, 0, 0.5).is_empty());
        // nothing is far enough
        assert!(distinct_best(&candidates, &taken, 3, 10.0).is_empty());
    }
}
