//! The report document: well-formed XHTML with inline SVG figures and tables, one file that
//! opens in any browser without network or JavaScript. Table cells carry their full-precision
//! value in `data-value` (and key cells an `id`), so scripts and tests can read the numbers back.

/// One table cell: what is shown, and the number behind it.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Text shown.
    pub text: String,
    /// Full-precision value, if numeric.
    pub value: Option<f64>,
    /// Element id, for cells others refer to.
    pub id: Option<String>,
}

impl Cell {
    /// A text cell.
    pub fn text(text: impl Into<String>) -> Self {
        Self { text: text.into(), value: None, id: None }
    }

    /// A numeric cell shown as `text`.
    pub fn number(value: f64, text: impl Into<String>) -> Self {
        Self { text: text.into(), value: Some(value), id: None }
    }

    /// The same cell with an id.
    pub fn with_id(mut self, id: impl Into<String>) -> Self {
        self.id = Some(id.into());
        self
    }
}

/// A table.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Element id.
    pub id: String,
    /// Caption.
    pub caption: String,
    /// Column headings.
    pub header: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<Cell>>,
}

/// A figure: an SVG drawing and its caption.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Element id (also the file name when the figures are written out one by one).
    pub id: String,
    /// Caption.
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

/// A section of the report.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Section {
    /// Heading.
    pub heading: String,
    /// Paragraphs before the figures.
    pub paragraphs: Vec<String>,
    /// Figures.
    pub figures: Vec<Figure>,
    /// Tables.
    pub tables: Vec<Table>,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Title.
    pub title: String,
    /// Data notices, shown in a box at the top.
    pub notices: Vec<String>,
    /// Sections.
    pub sections: Vec<Section>,
    /// Provenance: (what, value).
    pub provenance: Vec<(String, String)>,
}

/// `text` with the XML special characters escaped.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

const STYLE: &str = "body{font-family:sans-serif;max-width:760px;margin:2em auto;color:#111;line-height:1.4}\
h1{font-size:1.6em}h2{font-size:1.25em;border-bottom:1px solid #ccc;margin-top:2em}\
figure{margin:1.2em 0}figcaption{font-size:.9em;color:#333}svg{max-width:100%;height:auto}\
table{border-collapse:collapse;margin:1em 0;font-size:.9em}caption{text-align:left;font-weight:bold;margin-bottom:.3em}\
td,th{border:1px solid #bbb;padding:.25em .5em}td.n{text-align:right}.notice{background:#fff4d6;border:1px solid #e0b84c;padding:.5em 1em}";

impl Report {
    /// The report as one XHTML document.
    pub fn render(&self) -> String {
        let mut out = String::new();
        out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!DOCTYPE html>\n");
        out.push_str("<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"UTF-8\"/>\n");
        out.push_str(&format!("<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n", escape(&self.title)));
        out.push_str(&format!("<h1>{}</h1>\n", escape(&self.title)));
        if !self.notices.is_empty() {
            out.push_str("<div class=\"notice\" id=\"notices\">\n");
            for n in &self.notices {
                out.push_str(&format!("<p><strong>Note:</strong> {}</p>\n", escape(n)));
            }
            out.push_str("</div>\n");
        }
        for section in &self.sections {
            out.push_str(&format!("<h2>{}</h2>\n", escape(&section.heading)));
            for p in &section.paragraphs {
                out.push_str(&format!("<p>{}</p>\n", escape(p)));
            }
            for f in &section.figures {
                out.push_str(&format!(
                    "<figure id=\"{}\">\n{}\n<figcaption>{}</figcaption>\n</figure>\n",
                    escape(&f.id),
                    f.svg,
                    escape(&f.caption)
                ));
            }
            for t in &section.tables {
                out.push_str(&render_table(t));
            }
        }
        out.push_str("<h2>Provenance</h2>\n<table id=\"provenance\">\n");
        for (what, value) in &self.provenance {
            out.push_str(&format!("<tr><th>{}</th><td>{}</td></tr>\n", escape(what), escape(value)));
        }
        out.push_str("</table>\n</body>\n</html>\n");
        out
    }
}

fn render_table(t: &Table) -> String {
    let mut out = format!("<table id=\"{}\">\n<caption>{}</caption>\n<tr>", escape(&t.id), escape(&t.caption));
    for h in &t.header {
        out.push_str(&format!("<th>{}</th>", escape(h)));
    }
    out.push_str("</tr>\n");
    for row in &t.rows {
        out.push_str("<tr>");
        for cell in row {
            let id = cell.id.as_ref().map_or(String::new(), |id| format!(" id=\"{}\"", escape(id)));
            match cell.value {
                Some(v) if v.is_finite() => {
                    out.push_str(&format!("<td class=\"n\"{id} data-value=\"{v}\">{}</td>", escape(&cell.text)))
                }
                _ => out.push_str(&format!("<td{id}>{}</td>", escape(&cell.text))),
            }
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_escaped_xhtml() {
        let report = Report {
            title: "T1 <report> & more".into(),
            notices: vec!["synthetic".into()],
            sections: vec![Section {
                heading: "A".into(),
                paragraphs: vec!["x < y".into()],
                figures: vec![Figure {
                    id: "f".into(),
                    caption: "c".into(),
                    svg: "<svg xmlns=\"http://www.w3.org/2000/svg\"/>".into(),
                }],
                tables: vec![Table {
                    id: "t".into(),
                    caption: "t".into(),
                    header: vec!["a".into()],
                    rows: vec![vec![Cell::number(1.5, "1.5").with_id("one"), Cell::number(f64::NAN, "—")]],
                }],
            }],
            provenance: vec![("program".into(), "stratotether".into())],
        };
        let html = report.render();
        assert!(html.contains("T1 &lt;report&gt; &amp; more") && html.contains("x &lt; y"));
        assert!(html.contains("<td class=\"n\" id=\"one\" data-value=\"1.5\">1.5</td>"));
        assert!(!html.contains("NaN"));
    }
}
