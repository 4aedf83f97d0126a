//! The report's figures as SVG (plotters' SVG backend): line charts with units on the axes and
//! legends, and a bar chart with threshold lines. Sized for an A4 page (720 × 430 px).

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use thiserror::Error;

/// Figure width, px.
pub const WIDTH: u32 = 720;
/// Figure height, px.
pub const HEIGHT: u32 = 430;

/// A figure that could not be drawn.
#[derive(Debug, Error)]
#[error("drawing the figure `{title}`: {message}")]
pub struct FigureError {
    /// The figure.
    pub title: String,
    /// What went wrong.
    pub message: String,
}

/// One line of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label (empty: not in the legend).
    pub label: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
    /// Colour index in the palette, or `None` for light grey (a background family of lines).
    pub color: Option<usize>,
    /// Line width, px.
    pub width: u32,
}

impl Series {
    /// A coloured, labelled line.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Self {
        Self { label: label.into(), points, color: Some(color), width: 2 }
    }

    /// A thin grey unlabelled line.
    pub fn background(points: Vec<(f64, f64)>) -> Self {
        Self { label: String::new(), points, color: None, width: 1 }
    }
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(0, 0, 0),
];

fn colour(index: Option<usize>) -> RGBColor {
    index.map_or(RGBColor(190, 190, 190), |i| PALETTE[i % PALETTE.len()])
}

/// The range of `values` with a 5 % margin (a unit range around a constant).
fn padded(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        return (0.0, 1.0);
    }
    let span = (hi - lo).max(1e-9 * hi.abs().max(1.0));
    if span < 1e-6 * hi.abs().max(1.0) {
        return (lo - 0.5, hi + 0.5);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The caption, axes with their labels and the light grid shared by every figure.
fn axes<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
) -> Result<Chart<'a, 'b>, Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(46)
        // Room for a tick such as "25,000" and the rotated axis label beside it.
        .y_label_area_size(88)
        .build_cartesian_2d(x, y)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|v| tick_text(*v))
        .y_label_formatter(&|v| tick_text(*v))
        .label_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    Ok(chart)
}

/// A tick label: an integer without decimals and with thousands separators ("25,000", not
/// "25000.0"), else at most three decimals without trailing zeros.
fn tick_text(value: f64) -> String {
    if (value - value.round()).abs() < 1e-9 * value.abs().max(1.0) {
        return crate::numerics::text::grouped(value, 0);
    }
    let text = crate::numerics::text::grouped(value, 3);
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The corner of the plot area whose legend-sized box holds the fewest cells of a 50 × 50 grid
/// that `points` (data coordinates, in the ranges `x` and `y`) pass through: `labels` entries ≈ 24 px each on a ≈ 330 px high and
/// 620 px wide plot area, labels ≈ 9 px a character. Ties go to upper right, upper left, lower
/// right, lower left, in that order.
pub fn least_occupied_corner(
    points: &[(f64, f64)],
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    labels: usize,
    longest_label_chars: usize,
) -> SeriesLabelPosition {
    least_occupied(points, x, y, labels, longest_label_chars).0
}

/// The fraction of the plot area's height that a legend of `labels` entries takes.
fn legend_height_fraction(labels: usize) -> f64 {
    ((labels as f64 * 24.0 + 20.0) / 330.0).min(1.0)
}

/// [`least_occupied_corner`] with the number of data cells under the legend there.
fn least_occupied(
    points: &[(f64, f64)],
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    labels: usize,
    longest_label_chars: usize,
) -> (SeriesLabelPosition, usize) {
    let height = legend_height_fraction(labels);
    let width = ((longest_label_chars as f64 * 9.0 + 50.0) / 620.0).min(1.0);
    let (xs, ys) = (x.end - x.start, y.end - y.start);
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    // Cells of a 50 × 50 grid that data passes through: a dense line counts no more than a sparse one.
    let cells: std::collections::HashSet<(i64, i64)> = points
        .iter()
        .map(|(px, py)| (((px - x.start) / xs * 50.0).floor() as i64, ((py - y.start) / ys * 50.0).floor() as i64))
        .collect();
    let count = |right: bool, upper: bool| {
        cells
            .iter()
            .filter(|&&(cx, cy)| {
                let (fx, fy) = ((cx as f64 + 0.5) / 50.0, (cy as f64 + 0.5) / 50.0);
                let in_x = if right { fx >= 1.0 - width } else { fx <= width };
                let in_y = if upper { fy >= 1.0 - height } else { fy <= height };
                in_x && in_y
            })
            .count()
    };
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (position, right, upper) in corners {
        let n = count(right, upper);
        if n < best.0 {
            best = (n, position);
        }
    }
    (best.1, best.0)
}

/// The top of the y axis that keeps the legend off the data: `y.end` when a corner of the plot
/// is free of `points`, else raised so that a legend-high band above the data stays empty.
fn top_with_room_for_legend(
    points: &[(f64, f64)],
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    labels: usize,
    longest_label_chars: usize,
) -> f64 {
    if least_occupied(points, x, y.clone(), labels, longest_label_chars).1 == 0 {
        return y.end;
    }
    // At most 60 % of the height for the band: a long legend beside thin data is the lesser harm.
    y.start + (y.end - y.start) / (1.0 - legend_height_fraction(labels).min(0.6))
}

/// The points of line `points` with each segment sampled every 1/100 of the axes' spans, so
/// that a long straight segment through a corner counts as data there.
fn sampled(points: &[(f64, f64)], x: &std::ops::Range<f64>, y: &std::ops::Range<f64>) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(points.len());
    for w in points.windows(2) {
        let ((ax, ay), (bx, by)) = (w[0], w[1]);
        let steps = ((((bx - ax) / (x.end - x.start)).abs().max(((by - ay) / (y.end - y.start)).abs())) * 100.0)
            .ceil()
            .clamp(1.0, 1000.0) as usize;
        out.extend((0..steps).map(|k| {
            let f = k as f64 / steps as f64;
            (ax + f * (bx - ax), ay + f * (by - ay))
        }));
    }
    out.extend(points.last().copied());
    out
}

/// The legend box of the labelled series, in the corner `position`.
fn legend<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    position: SeriesLabelPosition,
) -> Result<(), Box<dyn std::error::Error>> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 16))
        .draw()?;
    Ok(())
}

fn error(title: &str, e: impl std::fmt::Display) -> FigureError {
    FigureError { title: title.to_string(), message: e.to_string() }
}

/// A line chart; `equal_aspect` keeps one unit on x as long as on y (plan views).
pub fn line_chart(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    equal_aspect: bool,
) -> Result<String, FigureError> {
    render(title, |root| draw_lines(root, title, x_label, y_label, series, equal_aspect))
}

/// Draws with `draw` on a fresh figure and returns its SVG.
fn render(
    title: &str,
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), Box<dyn std::error::Error>>,
) -> Result<String, FigureError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
        draw(&root).map_err(|e| error(title, e))?;
        root.present().map_err(|e| error(title, e))?;
    }
    Ok(svg)
}

fn draw_lines(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    equal_aspect: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    root.fill(&WHITE)?;
    let all = || series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1) = padded(all().map(|p| p.0));
    let (mut y0, mut y1) = padded(all().map(|p| p.1));
    let labels: Vec<&Series> = series.iter().filter(|s| !s.label.is_empty()).collect();
    let longest = labels.iter().map(|s| s.label.chars().count()).max().unwrap_or(0);
    let data = |x: std::ops::Range<f64>, y: std::ops::Range<f64>| -> Vec<(f64, f64)> {
        series.iter().flat_map(|s| sampled(&s.points, &x, &y)).collect()
    };
    if !labels.is_empty() {
        y1 = top_with_room_for_legend(&data(x0..x1, y0..y1), x0..x1, y0..y1, labels.len(), longest);
    }
    if equal_aspect {
        // Plot area ≈ 620 × 330 px: widen the narrower span.
        let (sx, sy) = ((x1 - x0) / 620.0, (y1 - y0) / 330.0);
        if sx < sy {
            let grow = (sy * 620.0 - (x1 - x0)) / 2.0;
            (x0, x1) = (x0 - grow, x1 + grow);
        } else {
            let grow = (sx * 330.0 - (y1 - y0)) / 2.0;
            (y0, y1) = (y0 - grow, y1 + grow);
        }
    }
    let mut chart = axes(root, title, x_label, y_label, x0..x1, y0..y1)?;
    for s in series.iter().filter(|s| s.color.is_none()).chain(series.iter().filter(|s| s.color.is_some())) {
        let style = ShapeStyle::from(colour(s.color)).stroke_width(s.width);
        let drawn = chart.draw_series(LineSeries::new(s.points.iter().copied(), style))?;
        if !s.label.is_empty() {
            drawn.label(s.label.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
        }
    }
    if !labels.is_empty() {
        legend(&mut chart, least_occupied_corner(&data(x0..x1, y0..y1), x0..x1, y0..y1, labels.len(), longest))?;
    }
    Ok(())
}

/// One bar of a bar chart.
#[derive(Debug, Clone, Copy)]
pub struct Bar {
    /// Position on x.
    pub x: f64,
    /// Height.
    pub y: f64,
    /// Colour index.
    pub color: usize,
}

/// A bar chart with horizontal threshold lines `(label, y, colour index)`.
pub fn bar_chart(
    title: &str,
    x_label: &str,
    y_label: &str,
    bars: &[Bar],
    width: f64,
    thresholds: &[(String, f64, usize)],
) -> Result<String, FigureError> {
    render(title, |root| draw_bars(root, title, x_label, y_label, bars, width, thresholds))
}

fn draw_bars(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    bars: &[Bar],
    width: f64,
    thresholds: &[(String, f64, usize)],
) -> Result<(), Box<dyn std::error::Error>> {
    root.fill(&WHITE)?;
    let (x0, x1) = padded(bars.iter().flat_map(|b| [b.x - width, b.x + width]));
    let top = bars.iter().map(|b| b.y).chain(thresholds.iter().map(|t| t.1)).fold(0.0, f64::max) * 1.08;
    // Bars fill from 0 to their height; threshold lines cross the whole width.
    let data = |y_top: f64| -> Vec<(f64, f64)> {
        let mut data: Vec<(f64, f64)> =
            bars.iter().flat_map(|b| (0..=20).map(move |k| (b.x, b.y * k as f64 / 20.0))).collect();
        for (_, y, _) in thresholds {
            data.extend(sampled(&[(x0, *y), (x1, *y)], &(x0..x1), &(0.0..y_top)));
        }
        data
    };
    let longest = thresholds.iter().map(|t| t.0.chars().count()).max().unwrap_or(0);
    let mut y_top = top.max(1.0);
    if !thresholds.is_empty() {
        y_top = top_with_room_for_legend(&data(y_top), x0..x1, 0.0..y_top, thresholds.len(), longest);
    }
    let mut chart = axes(root, title, x_label, y_label, x0..x1, 0.0..y_top)?;
    chart.draw_series(bars.iter().map(|b| {
        Rectangle::new([(b.x - width / 2.0, 0.0), (b.x + width / 2.0, b.y)], colour(Some(b.color)).filled())
    }))?;
    for (label, y, color) in thresholds {
        let style = ShapeStyle::from(colour(Some(*color))).stroke_width(2);
        chart
            .draw_series(LineSeries::new([(x0, *y), (x1, *y)], style))?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
    }
    legend(&mut chart, least_occupied_corner(&data(y_top), x0..x1, 0.0..y_top, thresholds.len(), longest))?;
    Ok(())
}

/// Renders the SVG figures to PNG with the system's fonts (loaded once).
pub struct PngRenderer {
    options: resvg::usvg::Options<'static>,
}

impl Default for PngRenderer {
    fn default() -> Self {
        Self::new()
    }
}

impl PngRenderer {
    /// A renderer with the system fonts; "sans-serif" is DejaVu Sans where installed.
    pub fn new() -> Self {
        let mut options = resvg::usvg::Options::default();
        let fonts = options.fontdb_mut();
        fonts.load_system_fonts();
        if fonts.faces().any(|f| f.families.iter().any(|(name, _)| name == "DejaVu Sans")) {
            fonts.set_sans_serif_family("DejaVu Sans");
        }
        Self { options }
    }

    /// Whether any font was found (without one the PNG has no text).
    pub fn has_fonts(&self) -> bool {
        !self.options.fontdb.is_empty()
    }

    /// The PNG of `svg`, at twice the SVG's size for print.
    pub fn png(&self, title: &str, svg: &str) -> Result<Vec<u8>, FigureError> {
        let tree = resvg::usvg::Tree::from_str(svg, &self.options).map_err(|e| error(title, e))?;
        let size = tree.size().to_int_size().scale_by(2.0).ok_or_else(|| error(title, "empty figure"))?;
        let mut pixmap =
            resvg::tiny_skia::Pixmap::new(size.width(), size.height()).ok_or_else(|| error(title, "empty figure"))?;
        resvg::render(&tree, resvg::tiny_skia::Transform::from_scale(2.0, 2.0), &mut pixmap.as_mut());
        pixmap.encode_png().map_err(|e| error(title, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_ticks_print_without_decimals() {
        assert_eq!(tick_text(25_000.0), "25,000");
        assert_eq!(tick_text(0.0), "0");
        assert_eq!(tick_text(-2.0), "-2");
        assert_eq!(tick_text(2.5), "2.5");
        assert_eq!(tick_text(0.125), "0.125");
    }

    #[test]
    fn the_legend_goes_to_the_corner_with_least_data() {
        let (x, y) = (0.0..10.0, 0.0..10.0);
        let rising: Vec<(f64, f64)> = sampled(&[(0.0, 0.0), (10.0, 10.0)], &x, &y);
        // A rising diagonal crosses the lower-left and upper-right corners.
        assert_eq!(least_occupied_corner(&rising, x.clone(), y.clone(), 2, 10), SeriesLabelPosition::UpperLeft);
        let falling: Vec<(f64, f64)> = sampled(&[(0.0, 10.0), (10.0, 0.0)], &x, &y);
        assert_eq!(least_occupied_corner(&falling, x.clone(), y.clone(), 2, 10), SeriesLabelPosition::UpperRight);
        // Data along the top: a lower corner.
        let top: Vec<(f64, f64)> = sampled(&[(0.0, 9.5), (10.0, 9.5)], &x, &y);
        assert_eq!(least_occupied_corner(&top, x.clone(), y.clone(), 2, 10), SeriesLabelPosition::LowerRight);
        // A segment whose ends lie outside the upper-left corner but which crosses it, and one
        // point in each other corner: the ends alone would leave upper left empty.
        let others = [(9.5, 9.5), (9.5, 0.5), (0.5, 0.5)];
        let ends: Vec<(f64, f64)> = [(0.0, 6.0), (4.0, 10.0)].into_iter().chain(others).collect();
        assert_eq!(least_occupied_corner(&ends, x.clone(), y.clone(), 2, 10), SeriesLabelPosition::UpperLeft);
        let mut crossing = sampled(&[(0.0, 6.0), (4.0, 10.0)], &x, &y);
        crossing.extend(others);
        assert_eq!(least_occupied_corner(&crossing, x.clone(), y.clone(), 2, 10), SeriesLabelPosition::UpperRight);
    }

    #[test]
    fn a_legend_never_covers_data() {
        // Data in all four corners (a zero line and two lines along the edges, as T_x, T_y, T_z
        // against altitude): the axis grows a free band on top and the legend goes there.
        let (x, y) = (0.0..10.0, 0.0..10.0);
        let mut data = sampled(&[(0.0, 0.2), (10.0, 0.2)], &x, &y);
        data.extend(sampled(&[(0.0, 5.0), (10.0, 5.0)], &x, &y));
        data.extend(sampled(&[(0.0, 9.8), (10.0, 9.8)], &x, &y));
        assert!(least_occupied(&data, x.clone(), y.clone(), 3, 10).1 > 0);
        let top = top_with_room_for_legend(&data, x.clone(), y.clone(), 3, 10);
        assert!(top > 10.0);
        let (corner, under) = least_occupied(&data, x.clone(), 0.0..top, 3, 10);
        assert_eq!((corner, under), (SeriesLabelPosition::UpperRight, 0));
        // A free corner leaves the axis alone.
        let rising = sampled(&[(0.0, 0.0), (10.0, 10.0)], &x, &y);
        assert_eq!(top_with_room_for_legend(&rising, x.clone(), y.clone(), 2, 10), 10.0);
    }

    #[test]
    fn charts_are_svg_with_titles_and_labels() {
        let svg = line_chart(
            "profile",
            "east (km)",
            "altitude (km)",
            &[Series::new("max", vec![(0.0, 1.0), (1.0, 2.0)], 0)],
            false,
        )
        .unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("altitude (km)") && svg.contains("\nmax\n"));
        let bars = bar_chart(
            "launch",
            "day",
            "kgf",
            &[Bar { x: 1.0, y: 5.0, color: 2 }],
            0.5,
            &[("allowable".into(), 4.0, 3)],
        )
        .unwrap();
        assert!(bars.contains("<rect") && bars.contains("allowable"));
        let png = PngRenderer::new().png("profile", &svg).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        // An empty or constant series still draws.
        assert!(line_chart("empty", "x", "y", &[], false).is_ok());
        assert!(line_chart("flat", "x", "y", &[Series::new("c", vec![(0.0, 3.0), (1.0, 3.0)], 1)], true).is_ok());
    }
}
