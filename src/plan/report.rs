//! The report plan: every input of `stratotether report` gathered and checked — the scenario's
//! flight system and wind series, its envelope and the levels 70 … 100 %, the design K_SF of the
//! launch screen, the ascent shown — then the study run ([`crate::studies::report`]) and drawn as
//! one self-contained XHTML document (its figures and tables drawn in `plan::document`).
//!
//! The files (the HTML, the figures as SVG and PNG) are the caller's to write: the document
//! renders itself ([`Report::render`]) and holds each figure's SVG.
//!
//! # Example
//! ```
//! use stratotether::plan::report::{ReportOverrides, ReportPlan};
//! use stratotether::scenario::load::Scenario;
//!
//! let scenario = Scenario::load("scenarios/t1.toml".as_ref())?;
//! let done = ReportPlan::new(&scenario, ReportOverrides::default())?.run(&|| ())?;
//! assert_eq!(done.study.records.len(), 124, "the bundled month");
//! let html = done.document.render();
//! assert!(html.contains("<svg") && html.contains("id=\"table-launch\""));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::document::document;
pub use super::document::FIGURE_IDS;
use super::envelope::EnvelopeScenario;
use super::flight::{Flight, FlightOverrides, WindInput};
use super::PlanError;
use crate::report::html::{Cell, Report, Section, Table};
use crate::scenario::load::Scenario;
use crate::studies::report::{report_study, ReportError, ReportInput, ReportStudy, REPORT_LEVELS};
use crate::weather::series::WindSeries;
use chrono::{DateTime, Utc};
use serde::{Serialize, Serializer};
use std::path::PathBuf;

/// What a report takes besides the scenario.
#[derive(Debug, Clone, Default)]
pub struct ReportOverrides {
    /// The wind series (`--wind FILE`; default the scenario's `[wind] series`).
    pub wind: WindInput,
    /// The launch whose ascent is drawn (`--ascent TIME`; default the one with the lowest peak
    /// tension). A valid time of the series.
    pub ascent: Option<DateTime<Utc>>,
}

/// A report ready to run.
#[derive(Debug, Clone)]
pub struct ReportPlan {
    flight: Flight<WindSeries>,
    envelope: EnvelopeScenario,
    level_scales: [f64; 4],
    design_safety_factor: f64,
    ascent: Option<DateTime<Utc>>,
}

impl ReportPlan {
    /// Reads the wind series and the envelope, resolves the levels and checks the launch screen's
    /// design K_SF and the ascent's time.
    pub fn new(scenario: &Scenario, overrides: ReportOverrides) -> Result<Self, PlanError> {
        let flight = Flight::load(scenario, &FlightOverrides { wind: overrides.wind, ..FlightOverrides::default() })?;
        let envelope = EnvelopeScenario::load(scenario, None)?;
        let mut level_scales = [0.0; 4];
        for (scale, level) in level_scales.iter_mut().zip(REPORT_LEVELS) {
            *scale = envelope.level(level)?.scale;
        }
        let design_safety_factor = flight.design_safety_factor.ok_or_else(|| PlanError::Missing {
            scenario: scenario.path.clone(),
            what: "the launch screen needs `mission.design_safety_factor`".into(),
        })?;
        if let Some(time) = overrides.ascent {
            if !flight.wind.instants().iter().any(|i| i.time == time) {
                return Err(PlanError::NoProfileAt { option: "--ascent", time });
            }
        }
        Ok(Self { flight, envelope, level_scales, design_safety_factor, ascent: overrides.ascent })
    }

    /// Makes the study and draws the document; `progress` is called after each of the study's
    /// four parts (levels, month, launch screen, design).
    pub fn run(self, progress: &(dyn Fn() + Sync)) -> Result<ReportDone, PlanError> {
        let f = &self.flight;
        let input = ReportInput {
            mission: &f.mission,
            series: &f.wind,
            envelope: self.envelope.wind_envelope(),
            level_scales: self.level_scales,
            density: f.scenario.density,
            solver: f.scenario.solver,
            design: f.scenario.design,
            design_safety_factor: self.design_safety_factor,
            ascent_at: self.ascent,
        };
        let study = report_study(&input, progress).map_err(|e| match e {
            ReportError::NoProfileAt(time) => PlanError::NoProfileAt { option: "--ascent", time },
            other => other.into(),
        })?;
        let document = document(&study, f, &self.envelope)?;
        Ok(ReportDone { flight: self.flight, study, document })
    }
}

/// A finished report.
#[derive(Debug, Clone)]
pub struct ReportDone {
    /// The flight and its series.
    pub flight: Flight<WindSeries>,
    /// Every number the report shows.
    pub study: ReportStudy,
    /// The document: sections with figures (SVG) and tables, and the provenance.
    pub document: Report,
}

/// The files a report was written to, as its JSON names them.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize)]
pub struct ReportFiles {
    /// The HTML file.
    pub output: PathBuf,
    /// The folder of the SVG figures, if written.
    pub svg_dir: Option<PathBuf>,
    /// The folder of the PNG figures, if written.
    pub png_dir: Option<PathBuf>,
}

/// A table cell in the JSON: its text, its full-precision value and its id.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CellReport {
    /// Text shown.
    pub text: String,
    /// Full-precision value, if numeric.
    pub value: Option<f64>,
    /// Element id.
    pub id: Option<String>,
}

/// A figure in the JSON: its id and caption.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FigureReport {
    /// Element id (the SVG and PNG files are named after it).
    pub id: String,
    /// Caption.
    pub caption: String,
}

/// A table in the JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableReport {
    /// Element id.
    pub id: String,
    /// Caption.
    pub caption: String,
    /// Header cells.
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<CellReport>>,
}

/// A section in the JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SectionReport {
    /// Heading.
    pub heading: String,
    /// Paragraphs.
    pub paragraphs: Vec<String>,
    /// Figures.
    pub figures: Vec<FigureReport>,
    /// Tables.
    pub tables: Vec<TableReport>,
}

/// Every number of a report's tables, its figures' captions and the files written
/// (`report --format json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HtmlReport {
    /// The document's title.
    pub title: String,
    /// The files written.
    #[serde(flatten)]
    pub files: ReportFiles,
    /// Notices (reconstructed envelope, synthetic series).
    pub notices: Vec<String>,
    /// The sections.
    pub sections: Vec<SectionReport>,
    /// Where every input came from, key by key, in order.
    #[serde(serialize_with = "in_order")]
    pub provenance: Vec<(String, String)>,
}

/// Pairs as one JSON object, keys in their order.
fn in_order<S: Serializer>(pairs: &[(String, String)], serializer: S) -> Result<S::Ok, S::Error> {
    serializer.collect_map(pairs.iter().map(|(k, v)| (k, v)))
}

fn table_report(t: &Table) -> TableReport {
    let cell = |c: &Cell| CellReport { text: c.text.clone(), value: c.value, id: c.id.clone() };
    TableReport {
        id: t.id.clone(),
        caption: t.caption.clone(),
        header: t.header.clone(),
        rows: t.rows.iter().map(|row| row.iter().map(cell).collect()).collect(),
    }
}

fn section_report(s: &Section) -> SectionReport {
    SectionReport {
        heading: s.heading.clone(),
        paragraphs: s.paragraphs.clone(),
        figures: s.figures.iter().map(|f| FigureReport { id: f.id.clone(), caption: f.caption.clone() }).collect(),
        tables: s.tables.iter().map(table_report).collect(),
    }
}

impl ReportDone {
    /// The number of figures.
    pub fn figures(&self) -> usize {
        self.document.sections.iter().map(|s| s.figures.len()).sum()
    }

    /// The report, naming the files it was written to.
    pub fn report(&self, files: ReportFiles) -> HtmlReport {
        let d = &self.document;
        HtmlReport {
            title: d.title.clone(),
            files,
            notices: d.notices.clone(),
            sections: d.sections.iter().map(section_report).collect(),
            provenance: d.provenance.clone(),
        }
    }
}
