//! The report: well-formed XHTML with every figure present and non-empty, and tables whose
//! numbers equal the JSON of the other commands.

use crate::cli::{json, scratch, stderr, stratotether};
use roxmltree::Document;
use serde_json::Value;

fn value_of(doc: &Document<'_>, id: &str) -> f64 {
    let node = doc.descendants().find(|n| n.attribute("id") == Some(id)).unwrap_or_else(|| panic!("no element #{id}"));
    node.attribute("data-value").unwrap_or_else(|| panic!("#{id} has no data-value")).parse().unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn the_report_is_well_formed_complete_and_agrees_with_the_other_commands() {
    let dir = scratch("report");
    let html = dir.join("t1.html");
    let svg_dir = dir.join("svg");
    let png_dir = dir.join("png");
    let out = stratotether(&[
        "report",
        "scenarios/t1.toml",
        "-o",
        html.to_str().unwrap(),
        "--svg-dir",
        svg_dir.to_str().unwrap(),
        "--png-dir",
        png_dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let text = std::fs::read_to_string(&html).unwrap();
    let options = roxmltree::ParsingOptions { allow_dtd: true, ..roxmltree::ParsingOptions::default() };
    let doc =
        Document::parse_with_options(&text, options).expect("the report is well-formed XML (XHTML with inline SVG)");
    assert_eq!(doc.root_element().tag_name().name(), "html");
    assert!(!text.contains("<script"), "no JavaScript");
    assert_eq!(
        text.matches("http").count(),
        text.matches("http://www.w3.org/").count(),
        "no network: only XML namespaces"
    );
    assert!(!text.contains("NaN"));

    let figures = [
        "fig-profiles",
        "fig-plan",
        "fig-tension",
        "fig-month-tension",
        "fig-month-ksf",
        "fig-month-theta",
        "fig-month-length",
        "fig-month-middle",
        "fig-displacement-east",
        "fig-displacement-north",
        "fig-launch",
        "fig-ascent",
    ];
    for id in figures {
        let figure =
            doc.descendants().find(|n| n.attribute("id") == Some(id)).unwrap_or_else(|| panic!("figure {id} missing"));
        let svg = figure.children().find(|n| n.tag_name().name() == "svg").unwrap_or_else(|| panic!("{id} has no svg"));
        let drawn =
            svg.descendants().filter(|n| matches!(n.tag_name().name(), "polyline" | "path" | "rect" | "line")).count();
        assert!(drawn > 10, "{id}: {drawn} drawing elements");
        let labels: String = svg.descendants().filter(|n| n.is_text()).filter_map(|n| n.text()).collect();
        assert!(
            labels.contains("(km)")
                || labels.contains("(kgf)")
                || labels.contains("days since")
                || labels.contains("(m)"),
            "{id}: axes with units"
        );
        let file = std::fs::read_to_string(svg_dir.join(format!("{id}.svg"))).unwrap();
        Document::parse(&file).unwrap_or_else(|e| panic!("{id}.svg: {e}"));
        let png = std::fs::read(png_dir.join(format!("{id}.png"))).unwrap();
        assert!(png.len() > 10_000 && &png[1..4] == b"PNG", "{id}.png");
    }
    assert!(text.contains("not ECMWF data"), "the synthetic-data notice");
    let provenance = doc.descendants().find(|n| n.attribute("id") == Some("provenance")).unwrap();
    let provenance_text: String = provenance.descendants().filter_map(|n| n.text()).collect();
    assert!(
        provenance_text.contains("stratotether 0.1.0") && provenance_text.contains("siziwangqi-2019-07-synthetic.csv")
    );

    // The design table equals `design --format json`.
    let design = json(&stratotether(&["design", "scenarios/t1.toml", "--format", "json"]));
    for (id, key) in [
        ("design-top_volume_m3", "top_volume_m3"),
        ("design-middle_volume_m3", "middle_volume_m3"),
        ("design-middle_tether_length_m", "middle_tether_length_m"),
        ("design-theta_ground_deg", "theta_ground_deg"),
        ("design-tether_length_m", "tether_length_m"),
        ("design-top_mass_kg", "top_mass_kg"),
    ] {
        assert!(close(value_of(&doc, id), design[key].as_f64().unwrap()), "{id}");
    }
    // The replay table equals `replay --format json`.
    let replay = json(&stratotether(&[
        "replay",
        "scenarios/t1.toml",
        "-o",
        dir.join("r.mcap").to_str().unwrap(),
        "--format",
        "json",
    ]));
    for key in ["max_tension_kgf", "ksf", "theta_ground_deg", "tether_length_m", "middle_altitude_m"] {
        for end in ["min", "max"] {
            let expected = replay["summary"][key][end].as_f64().unwrap();
            assert!(close(value_of(&doc, &format!("replay-{key}-{end}")), expected), "replay {key} {end}");
        }
    }
    // The launch counts equal `launch --format json`; the Table 3 rows equal `solve`.
    let launch: Value = json(&stratotether(&["launch", "scenarios/t1.toml", "--format", "json"]));
    for class in ["safe", "marginal", "dangerous"] {
        assert_eq!(value_of(&doc, &format!("launch-{class}")), launch["summary"][class].as_f64().unwrap(), "{class}");
    }
    for level in ["p70", "p80", "p90", "max"] {
        let solve = json(&stratotether(&["solve", "scenarios/t1.toml", "--envelope", level, "--format", "json"]));
        assert!(
            close(value_of(&doc, &format!("theta-{level}")), solve["theta_ground_deg"].as_f64().unwrap()),
            "θ at {level}"
        );
    }
    let single = json(&stratotether(&["solve", "scenarios/s2.toml", "--envelope", "p90", "--format", "json"]));
    assert!(
        close(value_of(&doc, "theta-single-p90"), single["theta_ground_deg"].as_f64().unwrap()),
        "S2 is T1 without its middle balloon"
    );
}

#[test]
fn report_bad_input() {
    let out = stratotether(&["report", "scenarios/t1-design.toml", "-o", "/tmp/never.html"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("this command needs a flight system"));
    let out = stratotether(&["report", "scenarios/t1.toml", "-o", "/tmp/never.html", "--ascent", "2030-01-01"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no profile at that valid time"));
}
