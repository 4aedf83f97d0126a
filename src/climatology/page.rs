//! The climatology page: per site a month × hour-of-day heatmap of the safe-launch fraction, and
//! a map of the sites coloured by the safe-launch fraction of their best month (plotters' SVG
//! backend, like the report's figures), in one self-contained XHTML document
//! ([`crate::report::html::Report`]; feature `report`). Each cell's number is also in a table (`data-value`), so the page
//! can be read back by scripts and tests.

use super::aggregate::{Aggregate, AggregateRow};
use crate::report::figures::FigureError;
use crate::report::html::{Cell, Figure, Report, Section, Table};
use plotters::prelude::*;
use std::collections::BTreeMap;

/// Heatmap size, px.
const MAP_SIZE: (u32, u32) = (720, 360);

/// The colour of a fraction in [0, 1] (red → yellow → green); grey for no profiles.
fn fraction_colour(f: Option<f64>) -> RGBColor {
    let Some(f) = f.filter(|f| f.is_finite()) else {
        return RGBColor(220, 220, 220);
    };
    let f = f.clamp(0.0, 1.0);
    let (r, g) =
        if f < 0.5 { (215.0, 48.0 + 2.0 * f * (220.0 - 48.0)) } else { (215.0 - 2.0 * (f - 0.5) * 190.0, 220.0) };
    RGBColor(r as u8, g as u8, 60)
}

fn error(title: &str, e: impl std::fmt::Display) -> FigureError {
    FigureError { title: title.to_string(), message: e.to_string() }
}

/// The month × hour heatmap of one site's rows.
pub fn heatmap_svg(site: &str, rows: &[&AggregateRow]) -> Result<String, FigureError> {
    let title = format!("{site}: safe-launch fraction by month and hour (UTC)");
    let cells: BTreeMap<(u32, u32), f64> =
        rows.iter().map(|r| ((r.month, r.hour_utc), r.safe_launch_fraction)).collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, MAP_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| error(&title, e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(45)
            .build_cartesian_2d(0u32..24u32, 1u32..13u32)
            .map_err(|e| error(&title, e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("hour of day, UTC")
            .y_desc("month")
            .x_labels(12)
            .y_labels(13)
            .y_label_formatter(&|m| if *m <= 12 { m.to_string() } else { String::new() })
            .draw()
            .map_err(|e| error(&title, e))?;
        chart
            .draw_series((1..=12u32).flat_map(|m| {
                let cells = &cells;
                (0..24u32).map(move |h| {
                    Rectangle::new([(h, m), (h + 1, m + 1)], fraction_colour(cells.get(&(m, h)).copied()).filled())
                })
            }))
            .map_err(|e| error(&title, e))?;
        root.present().map_err(|e| error(&title, e))?;
    }
    Ok(svg)
}

/// A site's best month.
#[derive(Debug, Clone, PartialEq)]
pub struct BestMonth {
    /// The site.
    pub site: String,
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
    /// The month, 1 … 12 (the earliest of equal ones).
    pub month: u32,
    /// Its safe-launch fraction over all hours (profile-weighted).
    pub safe_launch_fraction: f64,
}

/// Each site's best month, sites in the aggregate's order.
pub fn best_months(aggregate: &Aggregate) -> Vec<BestMonth> {
    // Per site (its first row): month → (profiles, safe profiles).
    type Months = BTreeMap<u32, (u64, f64)>;
    let mut sites: Vec<(&AggregateRow, Months)> = Vec::new();
    for r in &aggregate.rows {
        if sites.last().is_none_or(|s| s.0.site != r.site) {
            sites.push((r, BTreeMap::new()));
        }
        if let Some(site) = sites.last_mut() {
            let m = site.1.entry(r.month).or_insert((0, 0.0));
            m.0 += r.profiles;
            m.1 += r.safe_launch_fraction * r.profiles as f64;
        }
    }
    sites
        .into_iter()
        .filter_map(|(first, months)| {
            let fraction = |(n, safe): (u64, f64)| if n > 0 { safe / n as f64 } else { 0.0 };
            let (month, best) = months
                .into_iter()
                .map(|(m, v)| (m, fraction(v)))
                .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))?;
            Some(BestMonth {
                site: first.site.clone(),
                latitude_deg: first.latitude_deg,
                longitude_deg: first.longitude_deg,
                month,
                safe_launch_fraction: best,
            })
        })
        .collect()
}

/// The region map: every site at its coordinates, coloured by its best month's fraction.
pub fn region_map_svg(best: &[BestMonth]) -> Result<String, FigureError> {
    let title = "Sites by the safe-launch fraction of their best month";
    let pad = |lo: f64, hi: f64| {
        if hi - lo < 0.5 {
            (lo - 0.25, hi + 0.25)
        } else {
            (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
        }
    };
    let (lat0, lat1) = pad(
        best.iter().map(|b| b.latitude_deg).fold(f64::INFINITY, f64::min),
        best.iter().map(|b| b.latitude_deg).fold(f64::NEG_INFINITY, f64::max),
    );
    let (lon0, lon1) = pad(
        best.iter().map(|b| b.longitude_deg).fold(f64::INFINITY, f64::min),
        best.iter().map(|b| b.longitude_deg).fold(f64::NEG_INFINITY, f64::max),
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, MAP_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| error(title, e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(lon0..lon1, lat0..lat1)
            .map_err(|e| error(title, e))?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(245, 245, 245))
            .x_desc("longitude, ° E")
            .y_desc("latitude, ° N")
            .draw()
            .map_err(|e| error(title, e))?;
        chart
            .draw_series(best.iter().map(|b| {
                Circle::new(
                    (b.longitude_deg, b.latitude_deg),
                    8,
                    fraction_colour(Some(b.safe_launch_fraction)).filled(),
                )
            }))
            .map_err(|e| error(title, e))?;
        root.present().map_err(|e| error(title, e))?;
    }
    Ok(svg)
}

/// The page of `aggregate`, titled `title`, with `notices` at the top and `provenance` at the end.
pub fn climatology_page(
    title: &str,
    aggregate: &Aggregate,
    notices: Vec<String>,
    provenance: Vec<(String, String)>,
) -> Result<String, FigureError> {
    let best = best_months(aggregate);
    let mut overview = Section {
        heading: "Region".into(),
        paragraphs: vec![format!(
            "{} sites. Colours: the fraction of profiles whose lift-off is safe (red 0, yellow 0.5, green 1; grey: no \
             profiles). A day counts as having a window when a safe run of at least {} h starts on it.",
            best.len(),
            aggregate.window_h
        )],
        ..Section::default()
    };
    overview.figures.push(Figure {
        id: "region-map".into(),
        caption: "Best month per site".into(),
        svg: region_map_svg(&best)?,
    });
    overview.tables.push(Table {
        id: "best-months".into(),
        caption: "Best month per site".into(),
        header: ["site", "latitude °N", "longitude °E", "best month", "safe-launch fraction"]
            .map(String::from)
            .to_vec(),
        rows: best
            .iter()
            .map(|b| {
                vec![
                    Cell::text(b.site.clone()),
                    Cell::number(b.latitude_deg, format!("{:.3}", b.latitude_deg)),
                    Cell::number(b.longitude_deg, format!("{:.3}", b.longitude_deg)),
                    Cell::number(f64::from(b.month), b.month.to_string()),
                    Cell::number(b.safe_launch_fraction, format!("{:.3}", b.safe_launch_fraction))
                        .with_id(format!("best-{}", b.site)),
                ]
            })
            .collect(),
    });
    let mut sections = vec![overview];
    for name in best.iter().map(|b| &b.site) {
        let rows: Vec<&AggregateRow> = aggregate.rows.iter().filter(|r| &r.site == name).collect();
        let mut section = Section { heading: format!("Site {name}"), ..Section::default() };
        section.figures.push(Figure {
            id: format!("heatmap-{name}"),
            caption: format!("{name}: safe-launch fraction per month × hour of day"),
            svg: heatmap_svg(name, &rows)?,
        });
        section.tables.push(Table {
            id: format!("cells-{name}"),
            caption: format!("{name}: the heatmap's cells"),
            header: ["month", "hour UTC", "profiles", "safe", "hold", "days with window", "longest window h"]
                .map(String::from)
                .to_vec(),
            rows: rows
                .iter()
                .map(|r| {
                    vec![
                        Cell::number(f64::from(r.month), r.month.to_string()),
                        Cell::number(f64::from(r.hour_utc), r.hour_utc.to_string()),
                        Cell::number(r.profiles as f64, r.profiles.to_string()),
                        Cell::number(r.safe_launch_fraction, format!("{:.3}", r.safe_launch_fraction)),
                        Cell::number(r.hold_fraction, format!("{:.3}", r.hold_fraction)),
                        Cell::number(r.days_with_window, format!("{:.2}", r.days_with_window)),
                        Cell::number(r.longest_window_h, format!("{:.0}", r.longest_window_h)),
                    ]
                })
                .collect(),
        });
        sections.push(section);
    }
    Ok(Report { title: title.to_string(), notices, sections, provenance }.render())
}
