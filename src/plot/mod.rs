//! PNG/SVG figures with plotters and an embedded font (no system fonts needed).
//!
//! One generic chart type serves every figure of the tool: a set of [`Series`] drawn as
//! lines and/or markers on linear or logarithmic axes. Figure-specific code only builds
//! the series. Numerical modules never import this one.
use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

/// DejaVu Sans (Debian `fonts-dejavu-core`, free licence), embedded so that text renders
/// on machines without fonts.
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font is a valid TrueType file; registration cannot fail at run time
        // unless the asset is corrupted, in which case the drawing errors below say so.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// The legend box shared by every figure, at `position`.
fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), DrawFailure> {
    chart
        .configure_series_labels()
        .label_font((FAMILY, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(DrawFailure::from)
}

/// The size of the legend box of `labels` in fractions of a plot area of `plot_px` pixels:
/// plotters draws each entry 15 px high plus its spacing (about 22 px a line, 12 px of frame)
/// and as wide as its text (about 8.5 px a character at size 15) plus the 20 px line sample
/// and margins (about 50 px).
fn legend_box(labels: &[&str], plot_px: (f64, f64)) -> (f64, f64) {
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64;
    let (w, h) = (50.0 + 8.5 * chars, 12.0 + 22.0 * labels.len() as f64);
    (w / plot_px.0.max(1.0), h / plot_px.1.max(1.0))
}

/// The corner of the plot area whose legend box of `(w, h)` (fractions of the axes) covers
/// the fewest of `points` (fractions of the axes, 0 to 1 from the lower left), and how many
/// it covers. The upper corners first on a tie.
fn emptiest_corner(points: &[(f64, f64)], (w, h): (f64, f64)) -> (SeriesLabelPosition, usize) {
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let covered = |right: bool, upper: bool| {
        (points.iter())
            .filter(|&&(u, v)| {
                (if right { u >= 1.0 - w } else { u <= w }) && (if upper { v >= 1.0 - h } else { v <= h })
            })
            .count()
    };
    // the first of equally covered corners
    (corners.into_iter())
        .map(|(position, right, upper)| (position, covered(right, upper)))
        .min_by_key(|&(_, n)| n)
        .expect("four corners")
}

/// Colours of the series (Tableau 10, which has no pale yellow to vanish on white), by
/// order of first appearance of a label in a figure, so that a series keeps its colour in
/// every panel.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// Polyline through the points.
    Line,
    /// Circles at the points.
    Markers,
    /// Polyline with circles.
    LineMarkers,
    /// Dashed polyline (reference or exact curves).
    Dashed,
}

/// One curve of a chart.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
}

impl Series {
    /// A series with the given label, points and style.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            label: label.into(),
            points,
            style,
        }
    }
}

/// Axis scale.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// Linear axis.
    Linear,
    /// Base-10 logarithmic axis (non-positive values are dropped).
    Log,
}

/// A tick label of a log axis: the value to six significant figures, in exponent notation
/// below 10⁻³ and from 10⁵ on (the decades 10^k computed as powers carry round-off,
/// 0.09999999999999999 for 10⁻¹).
fn log_tick(v: &f64) -> String {
    let rounded: f64 = format!("{v:.5e}").parse().unwrap_or(*v);
    if rounded != 0.0 && !(1e-3..1e5).contains(&rounded.abs()) {
        format!("{rounded:e}")
    } else {
        format!("{rounded}")
    }
}

/// A chart: title, axis labels and scales, series.
#[derive(Clone, Debug)]
pub struct Chart {
    /// Title above the plot area.
    pub title: String,
    /// x-axis label (with unit).
    pub x_label: String,
    /// y-axis label (with unit).
    pub y_label: String,
    /// x-axis scale.
    pub x_scale: Scale,
    /// y-axis scale.
    pub y_scale: Scale,
    /// Curves.
    pub series: Vec<Series>,
    /// The y axis starts at zero or below (a quantity whose size, not its wiggle, is the
    /// point: an R-curve's G).
    pub y_from_zero: bool,
}

/// What the drawing backend (or the data) refused, as its message: plotters' errors are
/// generic over the backend, so only their text crosses into [`PlotError`].
#[derive(Debug)]
struct DrawFailure(String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawFailure {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        Self(e.to_string())
    }
}

/// Error of a figure: the file and what went wrong.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw figure {path}: {message}")]
pub struct PlotError {
    /// Output file.
    pub path: String,
    /// What failed.
    pub message: String,
}

impl Chart {
    /// A chart with linear axes and no series.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series: Vec::new(),
            y_from_zero: false,
        }
    }

    /// The y axis from zero (builder style; [`Chart::y_from_zero`]).
    pub fn y_from_zero(mut self) -> Self {
        self.y_from_zero = true;
        self
    }

    /// Adds a series (builder style).
    pub fn with(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Sets both axis scales (builder style).
    pub fn scales(mut self, x: Scale, y: Scale) -> Self {
        self.x_scale = x;
        self.y_scale = y;
        self
    }

    /// Writes the chart to `path`; the extension chooses the backend (`.png` or `.svg`).
    pub fn save(&self, path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
        save_panels(std::slice::from_ref(self), path, size)
    }

    /// Whether point `p` can be drawn: finite, and positive along a log axis.
    fn drawable(&self, p: (f64, f64)) -> bool {
        let on = |v: f64, scale: Scale| v.is_finite() && (scale == Scale::Linear || v > 0.0);
        on(p.0, self.x_scale) && on(p.1, self.y_scale)
    }

    fn range(&self, pick: impl Fn(&(f64, f64)) -> f64, scale: Scale) -> Result<(f64, f64), DrawFailure> {
        let values = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(&pick))
            .filter(|v| v.is_finite() && (scale == Scale::Linear || *v > 0.0));
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if !lo.is_finite() {
            return Err(DrawFailure("no finite data to plot".into()));
        }
        Ok(match scale {
            Scale::Linear => {
                // a span below 10⁻³ of the values' size is drawn as that: a constant carrying
                // round-off (a mixity of 90° ± 10⁻⁷) is a flat line, not magnified noise
                let least = 1e-3 * lo.abs().max(hi.abs());
                let pad = if hi - lo > least {
                    0.05 * (hi - lo)
                } else if least > 0.0 {
                    0.5 * least.max(hi - lo)
                } else {
                    0.5
                };
                (lo - pad, hi + pad)
            }
            Scale::Log => {
                // the decades around the data; an end that sits on a decade gets 3 % of the
                // span beyond it, so that its marker is not cut by the frame
                let (a, b) = (lo.log10(), hi.log10());
                let (l, h) = (a.floor(), b.ceil());
                let h = if h > l { h } else { l + 1.0 };
                let room = 0.03 * (h - l);
                let on_decade = |v: f64, decade: f64| (v - decade).abs() < 1e-9;
                (
                    10f64.powf(if on_decade(a, l) { l - room } else { l }),
                    10f64.powf(if on_decade(b, h) { h + room } else { h }),
                )
            }
        })
    }

    /// The points of every series, and 8 between each two neighbours of a drawn line, in
    /// fractions of the axes (x0..x1, y0..y1): where the legend must not go.
    fn occupied(&self, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> Vec<(f64, f64)> {
        let fraction = |v: f64, lo: f64, hi: f64, scale: Scale| match scale {
            Scale::Linear => (v - lo) / (hi - lo),
            Scale::Log => (v.ln() - lo.ln()) / (hi.ln() - lo.ln()),
        };
        let mut out = Vec::new();
        for s in &self.series {
            let pts: Vec<(f64, f64)> = (s.points.iter())
                .filter(|&&p| self.drawable(p))
                .map(|&(x, y)| (fraction(x, x0, x1, self.x_scale), fraction(y, y0, y1, self.y_scale)))
                .collect();
            out.extend_from_slice(&pts);
            if s.style != Style::Markers {
                for w in pts.windows(2) {
                    out.extend((1..9).map(|k| {
                        let t = k as f64 / 9.0;
                        (w[0].0 + t * (w[1].0 - w[0].0), w[0].1 + t * (w[1].1 - w[0].1))
                    }));
                }
            }
        }
        out
    }

    /// Draws the chart on `root`, each series in the colour `color` gives its label.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
        color: &dyn Fn(&str) -> RGBColor,
    ) -> Result<(), DrawFailure> {
        let (x0, x1) = self.range(|p| p.0, self.x_scale)?;
        let (mut y0, mut y1) = self.range(|p| p.1, self.y_scale)?;
        if self.y_from_zero && self.y_scale == Scale::Linear {
            y0 = y0.min(0.0);
        }
        let (width, height) = root.dim_in_pixel();
        let plot_px = (f64::from(width) - 102.0, f64::from(height) - 102.0);
        let labels: Vec<&str> = self.series.iter().map(|s| s.label.as_str()).collect();
        let (w, h) = legend_box(&labels, plot_px);
        let (mut legend, covered) = emptiest_corner(&self.occupied((x0, x1), (y0, y1)), (w, h));
        if covered > 0 && h < 0.5 {
            // no corner is free: room above the data for the legend
            y1 = match self.y_scale {
                Scale::Linear => y0 + (y1 - y0) / (1.0 - h),
                Scale::Log => y0 * (y1 / y0).powf(1.0 / (1.0 - h)),
            };
            legend = SeriesLabelPosition::UpperRight;
        }
        root.fill(&WHITE).map_err(DrawFailure::from)?;
        let mut builder = ChartBuilder::on(root);
        builder
            .caption(&self.title, (FAMILY, 22))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(78);
        match (self.x_scale, self.y_scale) {
            (Scale::Linear, Scale::Linear) => {
                let chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(DrawFailure::from)?;
                self.fill(chart, legend, color)
            }
            (Scale::Log, Scale::Linear) => {
                let chart = builder
                    .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                    .map_err(DrawFailure::from)?;
                self.fill(chart, legend, color)
            }
            (Scale::Linear, Scale::Log) => {
                let chart = builder
                    .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                    .map_err(DrawFailure::from)?;
                self.fill(chart, legend, color)
            }
            (Scale::Log, Scale::Log) => {
                let chart = builder
                    .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                    .map_err(DrawFailure::from)?;
                self.fill(chart, legend, color)
            }
        }
    }

    fn fill<'a, DB, X, Y>(
        &self,
        mut chart: ChartContext<'a, DB, Cartesian2d<X, Y>>,
        legend: SeriesLabelPosition,
        color_of: &dyn Fn(&str) -> RGBColor,
    ) -> Result<(), DrawFailure>
    where
        DB: DrawingBackend + 'a,
        X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
        Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    {
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style((FAMILY, 15))
            .axis_desc_style((FAMILY, 17))
            .light_line_style(RGBColor(235, 235, 235));
        if self.x_scale == Scale::Log {
            mesh.x_label_formatter(&log_tick);
        }
        if self.y_scale == Scale::Log {
            mesh.y_label_formatter(&log_tick);
        }
        mesh.draw().map_err(DrawFailure::from)?;
        for s in &self.series {
            let color = color_of(&s.label).to_rgba();
            let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|&p| self.drawable(p)).collect();
            let line_style = ShapeStyle {
                color,
                filled: false,
                stroke_width: 2,
            };
            let line = |c: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>| {
                c.draw_series(LineSeries::new(pts.clone(), line_style))
                    .map(|_| ())
                    .map_err(DrawFailure::from)
            };
            let anno = match s.style {
                Style::Line => chart.draw_series(LineSeries::new(pts.clone(), line_style)),
                Style::Dashed => chart.draw_series(DashedLineSeries::new(pts.clone(), 8, 5, line_style)),
                Style::Markers => chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled()))),
                Style::LineMarkers => {
                    line(&mut chart)?;
                    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                }
            }
            .map_err(DrawFailure::from)?;
            anno.label(&s.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], line_style));
        }
        draw_legend(&mut chart, legend)?;
        Ok(())
    }
}

/// Writes `charts` stacked top to bottom in one figure of `size` (each panel its own axes);
/// the extension of `path` chooses the backend (`.png` or `.svg`).
pub fn save_panels(charts: &[Chart], path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    register_font();
    let err = |m: DrawFailure| PlotError {
        path: path.display().to_string(),
        message: m.0,
    };
    fn draw_all<DB: DrawingBackend>(
        charts: &[Chart],
        root: DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), DrawFailure> {
        let mut labels: Vec<&str> = Vec::new();
        for s in charts.iter().flat_map(|c| &c.series) {
            if !labels.contains(&s.label.as_str()) {
                labels.push(&s.label);
            }
        }
        let color = |label: &str| PALETTE[labels.iter().position(|l| *l == label).unwrap_or(0) % PALETTE.len()];
        for (chart, area) in charts.iter().zip(root.split_evenly((charts.len().max(1), 1))) {
            chart.draw(&area, &color)?;
        }
        root.present().map_err(DrawFailure::from)
    }
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "png" => draw_all(charts, BitMapBackend::new(path, size).into_drawing_area()).map_err(err),
        "svg" => draw_all(charts, SVGBackend::new(path, size).into_drawing_area()).map_err(err),
        other => Err(err(DrawFailure(format!(
            "unknown figure extension '{other}' (allowed: png, svg)"
        )))),
    }
}

/// A filled contour (heat map) of a scalar field over a rectangle, with marked points.
pub struct Heatmap<'a> {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// x range.
    pub x_range: [f64; 2],
    /// y range.
    pub y_range: [f64; 2],
    /// The field.
    pub field: &'a dyn Fn(f64, f64) -> f64,
    /// Marker sets: label and points.
    pub markers: Vec<(String, Vec<(f64, f64)>)>,
    /// Closed curves drawn as lines over the field (a confidence region): label and points.
    pub contours: Vec<(String, Vec<(f64, f64)>)>,
    /// A logarithmic x axis (a factor coded in its logarithm); ignored unless the range is
    /// positive.
    pub x_log: bool,
    /// A logarithmic y axis, as `x_log`.
    pub y_log: bool,
}

/// Tick values of a log axis over `[a, b]` (0 < a < b): m × 10ᵏ inside it for m = 1, 1.5,
/// 2…9, or for m = 1, 2, 5 when those would be more than 10.
fn log_ticks([a, b]: [f64; 2]) -> Vec<f64> {
    if !(a > 0.0 && b > a) {
        return Vec::new();
    }
    let decades = a.log10().floor() as i32..=b.log10().ceil() as i32;
    let inside = |multipliers: &[f64]| -> Vec<f64> {
        (decades.clone())
            .flat_map(|k| multipliers.iter().map(move |m| m * 10f64.powi(k)))
            .filter(|v| (a..=b).contains(v))
            .collect()
    };
    let all = inside(&[1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    if all.len() > 10 {
        inside(&[1.0, 2.0, 5.0])
    } else {
        all
    }
}

/// A perceptually ordered colour ramp (dark blue → teal → yellow) for t ∈ [0, 1].
fn ramp(t: f64) -> RGBColor {
    let stops = [
        (0.0, (38, 24, 95)),
        (0.35, (33, 120, 142)),
        (0.7, (94, 201, 98)),
        (1.0, (253, 231, 37)),
    ];
    let t = t.clamp(0.0, 1.0);
    let k = stops.windows(2).position(|w| t <= w[1].0).unwrap_or(stops.len() - 2);
    let (a, b) = (stops[k], stops[k + 1]);
    let s = (t - a.0) / (b.0 - a.0);
    let mix = |x: u8, y: u8| (x as f64 + s * (y as f64 - x as f64)).round() as u8;
    RGBColor(mix(a.1 .0, b.1 .0), mix(a.1 .1, b.1 .1), mix(a.1 .2, b.1 .2))
}

impl Heatmap<'_> {
    /// The `i`-th of `n` grid lines over `[a, b]`: evenly spaced, or geometrically along a
    /// log axis.
    fn grid_line(i: usize, n: usize, [a, b]: [f64; 2], log: bool) -> f64 {
        let t = i as f64 / n as f64;
        if log {
            a * (b / a).powf(t)
        } else {
            a + (b - a) * t
        }
    }

    /// Writes a PNG (the colour scale runs over the field's range on a 120 × 120 grid, evenly
    /// spaced along each axis, in its logarithm along a log axis).
    pub fn save(&self, path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
        register_font();
        let err = |m: String| PlotError {
            path: path.display().to_string(),
            message: m,
        };
        let root = BitMapBackend::new(path, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let log = |[a, b]: [f64; 2], on: bool| on && a > 0.0 && b > a;
        let (x_log, y_log) = (log(self.x_range, self.x_log), log(self.y_range, self.y_log));
        let [x0, x1] = self.x_range;
        let [y0, y1] = self.y_range;
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(&self.title, (FAMILY, 22))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(78);
        // a log axis over less than a decade has no decade to label: ticks at 1–9 × 10ᵏ
        let (xt, yt) = (log_ticks(self.x_range), log_ticks(self.y_range));
        let (lo, hi) = match (x_log, y_log) {
            (false, false) => self.fill(builder.build_cartesian_2d(x0..x1, y0..y1), (x_log, y_log)),
            (true, false) => self.fill(
                builder.build_cartesian_2d((x0..x1).log_scale().with_key_points(xt), y0..y1),
                (x_log, y_log),
            ),
            (false, true) => self.fill(
                builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale().with_key_points(yt)),
                (x_log, y_log),
            ),
            (true, true) => self.fill(
                builder.build_cartesian_2d(
                    (x0..x1).log_scale().with_key_points(xt),
                    (y0..y1).log_scale().with_key_points(yt),
                ),
                (x_log, y_log),
            ),
        }
        .map_err(|e| err(e.0))?;
        root.draw(&Text::new(
            format!("Y from {lo:.4} (dark) to {hi:.4} (light)"),
            (90, size.1 as i32 - 18),
            (FAMILY, 14),
        ))
        .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))
    }

    /// Draws the field, the contours, the markers and the legend on the chart that `built`
    /// made; returns the field's range (lo, hi).
    fn fill<'a, DB, X, Y, E>(
        &self,
        built: Result<ChartContext<'a, DB, Cartesian2d<X, Y>>, DrawingAreaErrorKind<E>>,
        (x_log, y_log): (bool, bool),
    ) -> Result<(f64, f64), DrawFailure>
    where
        DB: DrawingBackend<ErrorType = E> + 'a,
        E: std::error::Error + Send + Sync,
        X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
        Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    {
        let mut chart = built.map_err(DrawFailure::from)?;
        let n = 120;
        let xs: Vec<f64> = (0..=n).map(|i| Self::grid_line(i, n, self.x_range, x_log)).collect();
        let ys: Vec<f64> = (0..=n).map(|j| Self::grid_line(j, n, self.y_range, y_log)).collect();
        let mid = |v: &[f64], i: usize, log: bool| {
            if log {
                (v[i] * v[i + 1]).sqrt()
            } else {
                0.5 * (v[i] + v[i + 1])
            }
        };
        let values: Vec<f64> = (0..n * n)
            .map(|k| (self.field)(mid(&xs, k / n, x_log), mid(&ys, k % n, y_log)))
            .collect();
        let (lo, hi) = values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style((FAMILY, 15))
            .axis_desc_style((FAMILY, 17))
            .disable_mesh();
        if x_log {
            mesh.x_label_formatter(&log_tick);
        }
        if y_log {
            mesh.y_label_formatter(&log_tick);
        }
        mesh.draw().map_err(DrawFailure::from)?;
        chart
            .draw_series((0..n * n).map(|k| {
                let (i, j) = (k / n, k % n);
                let t = if hi > lo { (values[k] - lo) / (hi - lo) } else { 0.5 };
                Rectangle::new([(xs[i], ys[j]), (xs[i + 1], ys[j + 1])], ramp(t).filled())
            }))
            .map_err(DrawFailure::from)?;
        for (label, pts) in &self.contours {
            let style = ShapeStyle {
                color: WHITE.to_rgba(),
                filled: false,
                stroke_width: 3,
            };
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), style))
                .map_err(DrawFailure::from)?
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        let marker_colors = [WHITE, RED, BLACK, MAGENTA, CYAN];
        for (k, (label, pts)) in self.markers.iter().enumerate() {
            let color = marker_colors[k % marker_colors.len()];
            if pts.is_empty() {
                // no legend entry for a set with nothing to show (a fit without failed runs)
                continue;
            }
            let size = if k == 0 { 4 } else { 7 };
            let style = ShapeStyle {
                color: color.to_rgba(),
                filled: k == 0,
                stroke_width: 2,
            };
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, size, style)))
                .map_err(DrawFailure::from)?
                .label(label.as_str())
                .legend(move |(x, y)| Circle::new((x + 10, y), size, style));
        }
        // over a filled field every corner covers data: the contours' and markers' legend
        // stays where the eye looks first
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok((lo, hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A curve points at each legend corner it leaves free: a rising R-curve with its plateau
    /// along the top leaves the lower right, a falling softening curve the upper right, a
    /// curve through every corner the first corner with the fewest points.
    #[test]
    fn the_legend_goes_to_the_corner_the_data_leave_free() {
        let curve =
            |f: fn(f64) -> f64| -> Vec<(f64, f64)> { (0..=100).map(|i| i as f64 / 100.0).map(|u| (u, f(u))).collect() };
        let corner = |points: &[(f64, f64)]| emptiest_corner(points, (0.45, 0.16)).0;
        let rising = curve(|u| (0.2 + 2.5 * u).min(0.95));
        assert_eq!(corner(&rising), SeriesLabelPosition::LowerRight);
        let falling = curve(|u| 1.0 - u);
        assert_eq!(corner(&falling), SeriesLabelPosition::UpperRight);
        let rising_line = curve(|u| u);
        assert_eq!(corner(&rising_line), SeriesLabelPosition::UpperLeft);
        assert_eq!(corner(&[]), SeriesLabelPosition::UpperRight);
        // a curve through all four corners: every one is covered, and says how much
        let zigzag = curve(|u| if u < 0.5 { 1.0 - 2.0 * u } else { 2.0 * u - 1.0 });
        let through = [zigzag, curve(|u| 1.0 - (2.0 * u - 1.0).abs())].concat();
        assert!(emptiest_corner(&through, (0.45, 0.16)).1 > 0);
    }

    /// A line's stretch between two far points counts where it is drawn, not only at its
    /// ends: the two-point diagonal from the lower left to the upper right occupies both of
    /// those corners.
    #[test]
    fn a_sparse_line_occupies_the_corners_it_crosses() {
        let chart = Chart {
            series: vec![Series::new("diagonal", vec![(0.0, 0.0), (10.0, 10.0)], Style::Line)],
            ..Chart::new("t", "x", "y")
        };
        let occupied = chart.occupied((0.0, 10.0), (0.0, 10.0));
        assert_eq!(occupied.len(), 2 + 8);
        assert!(occupied
            .iter()
            .any(|&(u, v)| u > 0.55 && u < 1.0 && v > 0.55 && v < 1.0));
        assert_eq!(
            emptiest_corner(&occupied, (0.45, 0.1)).0,
            SeriesLabelPosition::UpperLeft
        );
    }

    /// A log axis within one decade gets its 1, 1.5, 2–9 × 10ᵏ ticks; a wide one 1, 2, 5 × 10ᵏ.
    #[test]
    fn log_ticks_label_axes_shorter_than_a_decade() {
        assert_eq!(
            log_ticks([1100.0, 5800.0]),
            vec![1500.0, 2000.0, 3000.0, 4000.0, 5000.0]
        );
        assert_eq!(
            log_ticks([0.5, 200.0]),
            vec![0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0]
        );
        assert!(log_ticks([0.0, 1.0]).is_empty());
    }

    /// The legend box grows with its longest label and its number of entries.
    #[test]
    fn the_legend_box_is_as_wide_as_its_longest_label() {
        let (w1, h1) = legend_box(&["a"], (800.0, 400.0));
        let (w2, h2) = legend_box(&["a", "a much longer label of forty characters."], (800.0, 400.0));
        assert!((w1 - 58.5 / 800.0).abs() < 1e-12 && (h1 - 34.0 / 400.0).abs() < 1e-12);
        assert!((w2 - 390.0 / 800.0).abs() < 1e-12 && (h2 - 56.0 / 400.0).abs() < 1e-12);
    }

    /// A constant with round-off is drawn flat about its value; a log axis leaves room at a
    /// point that sits on a decade.
    #[test]
    fn axis_ranges_do_not_magnify_round_off_or_cut_points_on_a_decade() {
        let flat = Chart::new("t", "x", "y").with(Series::new(
            "psi",
            vec![(0.0, 90.0), (1.0, 90.0 + 1.6e-7), (2.0, 90.0 - 1e-7)],
            Style::Line,
        ));
        let (y0, y1) = flat.range(|p| p.1, Scale::Linear).unwrap();
        assert!(y0 < 89.96 && y1 > 90.04 && y1 - y0 < 0.1, "{y0} {y1}");
        let decades = Chart::new("t", "x", "y")
            .scales(Scale::Log, Scale::Log)
            .with(Series::new("e", vec![(0.1, 1e-3), (1.0, 1e-2)], Style::Markers));
        let (x0, x1) = decades.range(|p| p.0, Scale::Log).unwrap();
        assert!(x0 < 0.1 && x0 > 0.09 && x1 > 1.0 && x1 < 1.1, "{x0} {x1}");
        let inside = Chart::new("t", "x", "y")
            .scales(Scale::Log, Scale::Log)
            .with(Series::new("e", vec![(0.2, 1e-3), (5.0, 1e-2)], Style::Markers));
        assert_eq!(inside.range(|p| p.0, Scale::Log).unwrap(), (0.1, 10.0));
    }

    /// Log-axis tick labels read as the decades they are (the powers carry round-off), in
    /// exponent notation outside 10⁻³–10⁵; a log axis draws no point at zero or below (a
    /// law's traction at zero opening), a linear one draws them.
    #[test]
    fn log_axes_label_decades_cleanly_and_skip_what_they_cannot_draw() {
        assert_eq!(log_tick(&10f64.powf(-1.0)), "0.1");
        assert_eq!(log_tick(&0.09999999999999999), "0.1");
        assert_eq!(log_tick(&10f64.powf(-11.0)), "1e-11");
        assert_eq!(log_tick(&2500.0), "2500");
        assert_eq!(log_tick(&1e5), "1e5");
        let chart = Chart::new("t", "x", "y").scales(Scale::Log, Scale::Log);
        assert!(!chart.drawable((0.0, 1.0)) && !chart.drawable((1.0, 0.0)) && !chart.drawable((1.0, -1.0)));
        assert!(chart.drawable((1e-5, 1e-11)));
        let linear = Chart::new("t", "x", "y");
        assert!(linear.drawable((0.0, -1.0)) && !linear.drawable((f64::NAN, 1.0)));
    }
}
