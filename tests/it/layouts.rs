//! What the Foxglove-family viewers make of our logs with the shipped layouts, as far as it can be
//! checked without a browser (the real app's screenshots are in docs/guide/foxglove.md): every
//! JSON Schema a log embeds passes the rules of Lichtblick 1.10.8's `parseJsonSchema` (one `type`
//! per property, no `null`, arrays of scalars or objects only); every panel of every layout in
//! `tools/` (classic and current format) carries its title (both keys in the classic files,
//! Lichtblick's and Foxglove Studio's), keeps its legend out of the data without unrounded values,
//! and resolves against the decoded messages of real logs written by the CLI: the topic exists
//! with the right schema, a plotted path is a number at every held instant, a custom X axis pairs
//! with every series through the same filter, a sliced path has one entry per X entry, the
//! events table reads rows; the 3D panels hide the frames that would draw stray lines, and their
//! cameras frame the winch, the whole tether, both balloons and their labels at every instant of
//! the bundled month (the launch: the whole ascent, and its first steps in the low view).

use crate::cli::{scratch, stderr, stratotether};
use foxglove::messages::{FrameTransforms, SceneUpdate};
use foxglove::Decode;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One topic of an MCAP file: schema name and encoding, message encoding, schema bytes, and its
/// messages as (log time, data).
pub struct Topic {
    pub schema_name: String,
    schema_encoding: String,
    message_encoding: String,
    schema: Vec<u8>,
    pub messages: Vec<(u64, Vec<u8>)>,
}

pub fn read_log(log: &Log) -> BTreeMap<String, Topic> {
    let bytes = &log.bytes;
    let mut topics: BTreeMap<String, Topic> = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        let topic = topics.entry(m.channel.topic.clone()).or_insert_with(|| Topic {
            schema_name: schema.name.clone(),
            schema_encoding: schema.encoding.clone(),
            message_encoding: m.channel.message_encoding.clone(),
            schema: schema.data.to_vec(),
            messages: vec![],
        });
        topic.messages.push((m.log_time, m.data.to_vec()));
    }
    topics
}

/// Lichtblick 1.10.8 `mcap-support/parseJsonSchema.ts`, the checks that throw: the (sub)schema
/// must be `"type": "object"`; each property is a `oneOf` of numeric `const`s, or has a single
/// `type` among boolean, string (no `contentEncoding` but base64), number, integer, object
/// (recursively) and array, whose `items` are boolean, string (no `contentEncoding`), number,
/// integer or object (recursively). Anything else (a type union, `null`, `$ref`, no `type`) throws.
fn lichtblick_parse_json_schema(schema: &Value, name: &str) -> Result<(), String> {
    if schema.get("type") != Some(&Value::from("object")) {
        return Err(format!("Expected \"type\": \"object\" for schema {name}, got {:?}", schema.get("type")));
    }
    let empty = serde_json::Map::new();
    let properties = schema.get("properties").and_then(Value::as_object).unwrap_or(&empty);
    for (field, s) in properties {
        let path = format!("{name}.{field}");
        if let Some(alternatives) = s.get("oneOf").and_then(Value::as_array) {
            if alternatives.iter().all(|a| a.get("const").is_some_and(Value::is_number)) {
                continue;
            }
            return Err(format!("Unsupported type for {path}: oneOf alternatives must have number values"));
        }
        match s.get("type").and_then(Value::as_str) {
            Some("boolean" | "number" | "integer") => {}
            Some("string") => {
                let encoding = s.get("contentEncoding");
                if !(encoding.is_none() || encoding == Some(&Value::from("base64"))) {
                    return Err(format!("Unsupported contentEncoding {encoding:?} in {path}"));
                }
            }
            Some("object") => lichtblick_parse_json_schema(s, &path)?,
            Some("array") => {
                let items = s.get("items").ok_or_else(|| format!("no items for {path}"))?;
                match items.get("type").and_then(Value::as_str) {
                    Some("boolean" | "number" | "integer") => {}
                    Some("string") if items.get("contentEncoding").is_none() => {}
                    Some("object") => lichtblick_parse_json_schema(items, &path)?,
                    _ => return Err(format!("Unsupported type {:?} for array item {path}", items.get("type"))),
                }
            }
            _ => return Err(format!("Unsupported type {:?} for {path}", s.get("type"))),
        }
    }
    Ok(())
}

#[test]
fn the_schema_check_rejects_what_lichtblick_rejects() {
    let ok = serde_json::json!({"type": "object", "properties": {
        "a": {"type": "number"}, "b": {"type": "array", "items": {"type": "number"}},
        "c": {"type": "object", "properties": {"d": {"type": "string"}}}}});
    assert_eq!(lichtblick_parse_json_schema(&ok, "T"), Ok(()));
    for bad in [
        serde_json::json!({"type": "object", "properties": {"a": {"type": ["string", "null"]}}}),
        serde_json::json!({"type": "object", "properties": {"a": {"type": "null"}}}),
        serde_json::json!({"type": "object", "properties": {"a": {"$ref": "#/$defs/A"}}}),
        serde_json::json!({"type": "object", "properties": {"a": {"type": "array", "items": {"type": ["number", "null"]}}}}),
        serde_json::json!({"type": "object", "properties": {"a": {"type": "array", "items": {"type": "array"}}}}),
        serde_json::json!({"type": "object", "properties": {"a": {"anyOf": [{"type": "number"}, {"type": "null"}]}}}),
        serde_json::json!({"type": "object", "properties": {"a": {"type": "object", "properties": {"b": {}}}}}),
        serde_json::json!({"type": ["object", "null"]}),
    ] {
        assert!(lichtblick_parse_json_schema(&bad, "T").is_err(), "{bad}");
    }
}

/// The logs the layouts are checked against, written once by the CLI: the bundled T1 month, the
/// undersized T1 (failed instants), a day of T1 launches, an ensemble replay and a `simulate` run.
pub struct Logs {
    pub t1: Log,
    pub undersized: Log,
    pub launch: Log,
    pub ensemble: Log,
    pub simulate: Log,
}

/// One log, read into memory (its scratch folder is removed once the logs are written).
pub struct Log {
    /// Where it was written, for messages.
    pub path: PathBuf,
    pub bytes: Vec<u8>,
}

/// The files the logs are written to.
struct Paths {
    t1: PathBuf,
    undersized: PathBuf,
    launch: PathBuf,
    ensemble: PathBuf,
    simulate: PathBuf,
}

pub fn logs() -> &'static Logs {
    static LOGS: std::sync::OnceLock<Logs> = std::sync::OnceLock::new();
    LOGS.get_or_init(|| {
        let dir = scratch("layouts");
        let logs = Paths {
            t1: dir.join("t1.mcap"),
            undersized: dir.join("undersized.mcap"),
            launch: dir.join("launch.mcap"),
            ensemble: dir.join("ensemble.mcap"),
            simulate: dir.join("simulate.mcap"),
        };
        let run = |args: &[&str]| {
            let o = stratotether(args);
            assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        };
        for (scenario, out) in [("scenarios/t1.toml", &logs.t1), ("scenarios/t1-undersized.toml", &logs.undersized)] {
            run(&["replay", scenario, "-o", out.to_str().unwrap(), "--quiet"]);
        }
        let launch = logs.launch.to_str().unwrap();
        let day = ["--from", "2019-07-10T00:00Z", "--to", "2019-07-10T18:00Z"];
        run(&[&["launch", "scenarios/t1.toml"][..], &day, &["--mcap", launch, "--quiet"]].concat());
        let ensemble = logs.ensemble.to_str().unwrap();
        let wind = "tests/data/era5/euroc-ensemble.nc";
        run(&["replay", "scenarios/euroc.toml", "--wind", wind, "--members", "all", "-o", ensemble, "--quiet"]);
        let simulate = logs.simulate.to_str().unwrap();
        let gust = ["--gust", "5,10,8000,14000,2", "--duration-s", "20", "--segments", "30"];
        run(&[&["simulate", "scenarios/t1.toml"][..], &gust, &["--mcap", simulate, "--quiet"]].concat());
        let read = |path: PathBuf| Log { bytes: std::fs::read(&path).unwrap(), path };
        Logs {
            t1: read(logs.t1),
            undersized: read(logs.undersized),
            launch: read(logs.launch),
            ensemble: read(logs.ensemble),
            simulate: read(logs.simulate),
        }
    })
}

#[test]
fn every_embedded_json_schema_parses_in_lichtblick_and_messages_omit_absent_values() {
    let l = logs();
    let mut json_topics = 0;
    for path in [&l.t1, &l.undersized, &l.launch, &l.ensemble, &l.simulate] {
        for (name, topic) in read_log(path) {
            if topic.message_encoding != "json" {
                continue;
            }
            json_topics += 1;
            assert_eq!(topic.schema_encoding, "jsonschema", "{name}");
            let schema: Value = serde_json::from_slice(&topic.schema).unwrap();
            lichtblick_parse_json_schema(&schema, &topic.schema_name).unwrap_or_else(|e| panic!("{name}: {e}"));
            for (_, data) in &topic.messages {
                let text = std::str::from_utf8(data).unwrap();
                assert!(!text.contains("null"), "{name}: a message writes null: {text:.200}");
                let v: Value = serde_json::from_str(text).unwrap();
                for (key, value) in v.as_object().unwrap() {
                    let declared = schema["properties"][key]["type"].as_str();
                    let actual = match value {
                        Value::Number(n) if n.is_u64() && declared == Some("integer") => "integer",
                        Value::Number(_) => "number",
                        Value::String(_) => "string",
                        Value::Bool(_) => "boolean",
                        Value::Array(_) => "array",
                        Value::Object(_) => "object",
                        _ => "other",
                    };
                    assert_eq!(declared, Some(actual), "{name}.{key}");
                }
            }
        }
    }
    // A replay: state, two profiles, the events list; the launch: state, ascent, progress; the
    // ensemble: spread and members; simulate: state, profile, the events list.
    assert_eq!(json_topics, 4 + 4 + 3 + 2 + 3);
    // The failed instants of the undersized system have a state without tension, not a null one.
    let states = &read_log(&l.undersized)["/mission/state"].messages;
    let failed: Vec<Value> = states
        .iter()
        .map(|(_, d)| serde_json::from_slice::<Value>(d).unwrap())
        .filter(|v| v["status"] == "failed")
        .collect();
    assert_eq!(failed.len(), 3);
    assert!(failed.iter().all(|v| v.get("max_tension_kgf").is_none() && v["failure_reason"].is_string()));
}

/// A panel of a layout, whichever the format.
#[derive(Debug)]
enum Panel {
    Plot { axis: String, ys: Vec<String>, x: Option<String>, methods: Vec<Option<String>> },
    Scene { topic: String, camera: Camera, follow_tf: String, follow_mode: String, hidden: Vec<String>, aspect: f64 },
    Log { topic: String },
    Table { path: String },
    Raw { topic: String },
}

#[derive(Debug, Clone, Copy)]
struct Camera {
    distance: f64,
    phi_deg: f64,
    theta_offset_deg: f64,
    target_offset: [f64; 3],
    fovy_deg: f64,
}

fn camera(c: &Value) -> Camera {
    let f = |k: &str| c[k].as_f64().unwrap_or_else(|| panic!("cameraState.{k}"));
    let t: Vec<f64> = c["targetOffset"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    Camera {
        distance: f("distance"),
        phi_deg: f("phi"),
        theta_offset_deg: f("thetaOffset"),
        target_offset: [t[0], t[1], t[2]],
        fovy_deg: f("fovy"),
    }
}

/// The frames a 3D config hides (`transforms` entries with `visible: false`).
fn hidden_frames(config: &Value) -> Vec<String> {
    let transforms = config["transforms"].as_object().unwrap();
    transforms.iter().filter(|(_, v)| v["visible"] == false).map(|(k, _)| k.clone()).collect()
}

/// A Plot config: its legend kept off the data (hidden, or on top or to the left) and without the
/// values, which the viewer prints unrounded; `title_key` is where a classic panel's title is.
fn plot(config: &Value, title_key: Option<&str>) -> Panel {
    if let Some(key) = title_key {
        assert!(config["lichtblickPanelTitle"].is_string() && config[key].is_string(), "a Plot panel without {key}");
        assert!(config.get("title").is_none(), "`title` is not a Plot config key");
    }
    let legend = config["legendDisplay"].as_str().unwrap();
    assert!(config["showLegend"] == false || legend != "floating", "a legend floating over the data");
    assert_eq!(config["showPlotValuesInLegend"], false, "unrounded values in the legend");
    let paths = config["paths"].as_array().unwrap();
    let axis = config["xAxisVal"].as_str().unwrap().to_string();
    assert!(["timestamp", "custom", "currentCustom"].contains(&axis.as_str()), "xAxisVal {axis}");
    Panel::Plot {
        axis,
        ys: paths.iter().map(|p| p["value"].as_str().unwrap().to_string()).collect(),
        x: config["xAxisPath"]["value"].as_str().map(String::from),
        methods: paths.iter().map(|p| p["timestampMethod"].as_str().map(String::from)).collect(),
    }
}

/// The viewer's layout area (1600 × 1000 window less its bars) and a panel's title bar, px.
const AREA_PX: (f64, f64) = (1600.0, 880.0);
const TAB_BAR_PX: f64 = 30.0;
const PANEL_BAR_PX: f64 = 28.0;

/// Each classic panel's (width, height) in px, from the mosaic tree's split percentages (a Tab
/// panel's content below its tab bar).
fn classic_sizes(node: &Value, size: (f64, f64), config: &Value, out: &mut BTreeMap<String, (f64, f64)>) {
    if let Some(id) = node.as_str() {
        out.insert(id.to_string(), size);
        if id.starts_with("Tab!") {
            for tab in config[id]["tabs"].as_array().unwrap() {
                classic_sizes(&tab["layout"], (size.0, size.1 - TAB_BAR_PX), config, out);
            }
        }
        return;
    }
    let f = node["splitPercentage"].as_f64().unwrap() / 100.0;
    let (first, second) = if node["direction"] == "row" {
        ((size.0 * f, size.1), (size.0 * (1.0 - f), size.1))
    } else {
        ((size.0, size.1 * f), (size.0, size.1 * (1.0 - f)))
    };
    classic_sizes(&node["first"], first, config, out);
    classic_sizes(&node["second"], second, config, out);
}

fn scene(c: &Value, size: (f64, f64)) -> Panel {
    Panel::Scene {
        topic: c["topics"].as_object().unwrap().keys().next().unwrap().clone(),
        camera: camera(&c["cameraState"]),
        follow_tf: c["followTf"].as_str().unwrap().into(),
        follow_mode: c["followMode"].as_str().unwrap().into(),
        hidden: hidden_frames(c),
        aspect: size.0 / (size.1 - PANEL_BAR_PX),
    }
}

fn classic_panels(layout: &Value) -> Vec<Panel> {
    let config = &layout["configById"];
    let mut sizes = BTreeMap::new();
    classic_sizes(&layout["layout"], AREA_PX, config, &mut sizes);
    let mut panels = vec![];
    for (id, c) in config.as_object().unwrap() {
        let s = |k: &str| c[k].as_str().unwrap_or_else(|| panic!("{id}: {k}")).to_string();
        // Both title keys: Lichtblick reads the first (since v1.15), Foxglove Studio 1.x the second.
        for key in ["lichtblickPanelTitle", "foxglovePanelTitle"] {
            assert!(c[key].as_str().is_some_and(|t| !t.is_empty()), "{id}: no {key}");
        }
        let size = *sizes.get(id).unwrap_or_else(|| panic!("{id} is not in the layout"));
        panels.push(match id.split('!').next().unwrap() {
            "Plot" => plot(c, Some("foxglovePanelTitle")),
            "3D" => scene(c, size),
            "RosOut" => Panel::Log { topic: s("topicToRender") },
            "RawMessages" => Panel::Raw { topic: s("topicPath") },
            "Table" => Panel::Table { path: s("topicPath") },
            "Tab" => continue,
            other => panic!("{id}: panel type {other} not checked"),
        });
    }
    panels
}

fn current_panels(content: &Value, size: (f64, f64), panels: &mut Vec<Panel>) {
    match content["type"].as_str().unwrap() {
        "split" => {
            let items = content["items"].as_array().unwrap();
            let total: f64 = items.iter().map(|i| i["proportion"].as_f64().unwrap()).sum();
            for i in items {
                let f = i["proportion"].as_f64().unwrap() / total;
                let part = if content["direction"] == "row" { (size.0 * f, size.1) } else { (size.0, size.1 * f) };
                current_panels(&i["content"], part, panels);
            }
        }
        "tabs" => {
            for tab in content["tabs"].as_array().unwrap() {
                assert!(tab["title"].is_string(), "a tab without a title");
                current_panels(&tab["content"], (size.0, size.1 - TAB_BAR_PX), panels);
            }
        }
        "panel" => {
            let c = &content["config"];
            let s = |k: &str| c[k].as_str().unwrap().to_string();
            assert!(content["title"].is_string(), "a panel without a title");
            panels.push(match content["panelType"].as_str().unwrap() {
                "Plot" => plot(c, None),
                "ThreeDee" => scene(c, size),
                "Log" => Panel::Log { topic: s("topicToRender") },
                "RawMessages" => Panel::Raw { topic: s("topicPath") },
                "Table" => Panel::Table { path: s("topicPath") },
                other => panic!("panel type {other} not checked"),
            });
        }
        other => panic!("container {other} not checked"),
    }
}

fn layout_panels(file: &str) -> Vec<Panel> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools").join(file);
    let layout: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    if layout.get("configById").is_some() {
        classic_panels(&layout)
    } else {
        assert_eq!(layout["version"], 1, "{file}");
        let mut panels = vec![];
        current_panels(&layout["content"], AREA_PX, &mut panels);
        panels
    }
}

/// A message path of the subset the layouts use: `/topic` or `/topic{filter}`, then `.field`s
/// (nested allowed), optionally `[:]`; anything else fails, so that a layout cannot use syntax
/// this test does not check.
#[derive(Debug, PartialEq)]
struct MessagePath {
    topic: String,
    filter: Option<Filter>,
    fields: Vec<String>,
    sliced: bool,
}

/// `{field=="text"}` or `{field>="number"}`: which messages the path reads.
#[derive(Debug, PartialEq)]
enum Filter {
    Equals(String, String),
    AtLeast(String, f64),
}

impl Filter {
    /// The message passes: the field exists and compares (a missing field fails, as in the viewer).
    fn passes(&self, message: &Value) -> bool {
        match self {
            Self::Equals(field, text) => message.get(field).and_then(Value::as_str) == Some(text.as_str()),
            Self::AtLeast(field, min) => message.get(field).and_then(Value::as_f64).is_some_and(|v| v >= *min),
        }
    }
}

fn message_path(path: &str) -> MessagePath {
    assert!(path.starts_with('/'), "{path}");
    let (path, sliced) = path.strip_suffix("[:]").map_or((path, false), |p| (p, true));
    let (topic_and_filter, fields) = path.split_once('.').unwrap_or_else(|| panic!("{path}: no field"));
    let (topic, filter) = match topic_and_filter.split_once('{') {
        None => (topic_and_filter.to_string(), None),
        Some((topic, rest)) => {
            let inner = rest.strip_suffix('}').unwrap_or_else(|| panic!("{path}: filter"));
            let filter = if let Some((field, text)) = inner.split_once("==") {
                let text = text.strip_prefix('"').and_then(|t| t.strip_suffix('"')).expect("a quoted value");
                Filter::Equals(field.into(), text.into())
            } else if let Some((field, min)) = inner.split_once(">=") {
                // Quoted: Lichtblick parses an unquoted integer as a BigInt, which its custom-X plot
                // cannot serialise (the panel fails); it compares the field with the string as a number.
                let min = min.strip_prefix('"').and_then(|m| m.strip_suffix('"'));
                Filter::AtLeast(
                    field.into(),
                    min.unwrap_or_else(|| panic!("{path}: an unquoted number")).parse().unwrap(),
                )
            } else {
                panic!("{path}: filter {inner}")
            };
            (topic.to_string(), Some(filter))
        }
    };
    assert!(topic.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '/'), "{path}: topic {topic}");
    let fields: Vec<String> = fields.split('.').map(String::from).collect();
    for f in &fields {
        assert!(!f.is_empty() && f.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'), "{path}: field {f:?}");
    }
    MessagePath { topic, filter, fields, sliced }
}

#[test]
fn the_message_path_subset_parses_filters() {
    let p = message_path("/mission/state{status==\"ok\"}.top_balloon.helium_kg");
    assert_eq!(p.topic, "/mission/state");
    assert_eq!(p.filter, Some(Filter::Equals("status".into(), "ok".into())));
    assert_eq!(p.fields, ["top_balloon", "helium_kg"]);
    let p = message_path("/launch/progress.max_tension_so_far_kgf[:]");
    assert!(p.sliced && p.filter.is_none());
    let p = message_path("/mission/state{winch_speed_m_per_h>=\"0\"}.payout_rate_m_per_h");
    let passes = |v: Value| p.filter.as_ref().unwrap().passes(&v);
    assert!(passes(serde_json::json!({"winch_speed_m_per_h": 0.0})));
    assert!(!passes(serde_json::json!({"status": "ok"})), "a missing field does not pass");
}

fn field<'a>(message: &'a Value, fields: &[String]) -> Option<&'a Value> {
    fields.iter().try_fold(message, |v, f| v.get(f))
}

/// A plotted value: a number, or a string the viewer reads as one (`+value`; `NaN` is a gap).
fn plottable(v: &Value) -> bool {
    v.is_number() || v.as_str().is_some_and(|s| s == "NaN" || s.parse::<f64>().is_ok())
}

/// Checks every panel of `file` against the log at `path`; returns (plots, points) checked.
fn check_layout(file: &str, path: &Log) -> (usize, usize) {
    let topics = read_log(path);
    let decoded = |topic: &str| -> Vec<Value> {
        let t = topics.get(topic).unwrap_or_else(|| panic!("{file}: topic {topic} is not in {}", path.path.display()));
        assert_eq!(t.message_encoding, "json", "{file}: {topic} is plotted but not JSON");
        t.messages.iter().map(|(_, d)| serde_json::from_slice(d).unwrap()).collect()
    };
    // The values a path reads, message by message (those its filter passes).
    let values = |p: &MessagePath| -> Vec<Option<Value>> {
        decoded(&p.topic)
            .iter()
            .filter(|m| p.filter.as_ref().is_none_or(|f| f.passes(m)))
            .map(|m| field(m, &p.fields).cloned())
            .collect()
    };
    let (mut plots, mut points) = (0, 0);
    for panel in layout_panels(file) {
        match panel {
            Panel::Plot { axis, ys, x, methods } if axis != "currentCustom" => {
                plots += 1;
                // A custom X pairs its values with every series' by index: the same messages.
                let x = x.map(|x| message_path(&x));
                let xs = x.as_ref().map(|x| {
                    let xs = values(x);
                    assert!(xs.iter().all(|v| v.as_ref().is_some_and(Value::is_number)), "{file}: {x:?}: numbers");
                    assert!(!xs.is_empty(), "{file}: {x:?} reads nothing");
                    xs.len()
                });
                for (y, method) in ys.iter().zip(&methods) {
                    assert_eq!(method.as_deref(), Some("receiveTime"), "{file}: {y}: the log time is the valid time");
                    let p = message_path(y);
                    assert!(!p.sliced, "{file}: {y}: a time plot of an array");
                    if let Some(x) = &x {
                        assert_eq!(
                            (&p.topic, &p.filter),
                            (&x.topic, &x.filter),
                            "{file}: {y}: its X reads other messages"
                        );
                    }
                    let vs = values(&p);
                    assert!(vs.iter().all(|v| v.as_ref().is_some_and(Value::is_number)), "{file}: {y}: a gap");
                    if let Some(n) = xs {
                        assert_eq!(vs.len(), n, "{file}: {y}: one value per X value");
                    }
                    assert!(!vs.is_empty(), "{file}: {y}: nothing");
                    points += vs.len();
                }
            }
            Panel::Plot { ys, x, .. } => {
                plots += 1;
                let x = message_path(&x.unwrap_or_else(|| panic!("{file}: an X-Y plot without xAxisPath")));
                assert!(x.sliced, "{file}: {x:?}: a currentCustom x axis must slice an array");
                let x_messages = decoded(&x.topic);
                for y in &ys {
                    let p = message_path(y);
                    assert!(p.sliced, "{file}: {y} against {x:?}");
                    let y_messages = decoded(&p.topic);
                    // Each y message pairs with the latest x message at or before it (log order).
                    let x_times: Vec<u64> = topics[&x.topic].messages.iter().map(|(t, _)| *t).collect();
                    let y_times: Vec<u64> = topics[&p.topic].messages.iter().map(|(t, _)| *t).collect();
                    let mut non_empty = 0;
                    for (m, t) in y_messages.iter().zip(&y_times) {
                        let k = x_times.iter().rposition(|xt| xt <= t).expect("an X before every Y");
                        let xs = field(&x_messages[k], &x.fields).and_then(Value::as_array).expect("an X array");
                        let vs = field(m, &p.fields).and_then(Value::as_array).expect("a Y array");
                        assert_eq!(xs.len(), vs.len(), "{file}: {y} against {x:?}: one y per x");
                        assert!(xs.iter().all(Value::is_number) && vs.iter().all(plottable), "{file}: {y}");
                        non_empty += usize::from(xs.len() > 1);
                        points += xs.len();
                    }
                    assert!(non_empty > 0, "{file}: {y}: no profile");
                }
            }
            Panel::Scene { topic, hidden, .. } => {
                let t = topics.get(&topic).unwrap_or_else(|| panic!("{file}: 3D topic {topic} absent"));
                assert_eq!(t.schema_name, "foxglove.SceneUpdate", "{file}: {topic}");
                assert!(!t.messages.is_empty());
                // No frame axis or frame-to-frame link across the scene: only `site` is drawn.
                for frame in ["frame:world", "frame:ascent_view"] {
                    assert!(hidden.iter().any(|h| h == frame), "{file}: {frame} is drawn");
                }
            }
            Panel::Log { topic } => {
                let t = topics.get(&topic).unwrap_or_else(|| panic!("{file}: log topic {topic} absent"));
                assert_eq!(t.schema_name, "foxglove.Log", "{file}: {topic}");
            }
            Panel::Table { path } => {
                let p = message_path(&path);
                assert!(!p.sliced && p.filter.is_none(), "{file}: {path}");
                for rows in values(&p) {
                    for row in rows.as_ref().and_then(Value::as_array).expect("an array of rows") {
                        assert!(["time", "level", "event"].iter().all(|k| row[k].is_string()), "{file}: {row}");
                    }
                }
            }
            Panel::Raw { topic } => assert!(topics.contains_key(&topic), "{file}: raw topic {topic} absent"),
        }
    }
    (plots, points)
}

#[test]
fn every_panel_of_every_layout_reads_fields_the_logs_write() {
    let l = logs();
    let nodes: usize = read_log(&l.t1)["/tether/profile"]
        .messages
        .iter()
        .map(|(_, d)| serde_json::from_slice::<Value>(d).unwrap()["altitude_m"].as_array().unwrap().len())
        .sum();
    assert!(nodes > 124 * 20, "{nodes} nodes");
    for file in ["foxglove-layout.json", "foxglove-layout.current.json"] {
        let (plots, points) = check_layout(file, &l.t1);
        assert_eq!(plots, 12, "{file}: 9 time plots and 3 tether profiles");
        // 124 held instants: 12 series at every one (both balloons' helium and overpressure, nested
        // in `top_balloon` / `middle_balloon`), the winch's 3 from the second one on, and every
        // node of every instant's tether in each of the 3 profile plots.
        assert_eq!(points, 12 * 124 + 3 * 123 + 3 * nodes, "{file}");
        check_layout(file, &l.undersized);
    }
    for file in ["foxglove-launch-layout.json", "foxglove-launch-layout.current.json"] {
        assert_eq!(check_layout(file, &l.launch).0, 2, "{file}: this ascent, and every launch");
    }
    for file in ["foxglove-ensemble-layout.json", "foxglove-ensemble-layout.current.json"] {
        // 4 bands of median, min and max, and held beside members, at each of the 3 instants.
        assert_eq!(check_layout(file, &l.ensemble), (5, (4 * 3 + 2) * 3), "{file}");
    }
    for file in ["foxglove-simulate-layout.json", "foxglove-simulate-layout.current.json"] {
        assert_eq!(check_layout(file, &l.simulate).0, 11, "{file}: 8 time plots and 3 tether profiles");
    }
}

/// Where a point of the site frame lands on a panel of `aspect` (width / height) seen by `camera`
/// around `target`, as (x, y) in [-1, 1] when in view: the 3D panel's camera placement (three.js
/// spherical coordinates of (distance, phi, -thetaOffset) turned z-up, looking at the target,
/// horizon level, vertical field of view fovy).
fn project(camera: &Camera, aspect: f64, target: [f64; 3], p: [f64; 3]) -> (f64, f64) {
    let (phi, theta) = (camera.phi_deg.to_radians(), camera.theta_offset_deg.to_radians());
    let d = camera.distance;
    let eye =
        [target[0] - d * phi.sin() * theta.sin(), target[1] - d * phi.sin() * theta.cos(), target[2] + d * phi.cos()];
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross =
        |a: [f64; 3], b: [f64; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let unit = |a: [f64; 3]| {
        let n = dot(a, a).sqrt();
        [a[0] / n, a[1] / n, a[2] / n]
    };
    let forward = unit(sub(target, eye));
    let right = unit(cross(forward, [0.0, 0.0, 1.0]));
    let up = cross(right, forward);
    let v = sub(p, eye);
    let depth = dot(v, forward);
    assert!(depth > 0.0, "behind the camera");
    let tan_v = (camera.fovy_deg.to_radians() / 2.0).tan();
    (dot(v, right) / (depth * tan_v * aspect), dot(v, up) / (depth * tan_v))
}

/// The points a viewer must see in one scene: tether nodes, balloon tops and bottoms, markers,
/// label anchors, the winch.
fn scene_points(scene: &SceneUpdate) -> Vec<[f64; 3]> {
    let mut points = vec![];
    for e in &scene.entities {
        for l in &e.lines {
            let o = l.pose.unwrap().position.unwrap();
            points.extend(l.points.iter().map(|p| [o.x + p.x, o.y + p.y, o.z + p.z]));
        }
        for s in &e.spheres {
            let (c, size) = (s.pose.unwrap().position.unwrap(), s.size.unwrap());
            points.push([c.x, c.y, c.z + size.z / 2.0]);
            points.push([c.x, c.y, c.z - size.z / 2.0]);
        }
        for t in &e.texts {
            let c = t.pose.unwrap().position.unwrap();
            points.push([c.x, c.y, c.z]);
        }
        for c in &e.cubes {
            let c = c.pose.unwrap().position.unwrap();
            points.push([c.x, c.y, c.z]);
        }
    }
    points
}

/// The 3D panels of a layout: (camera, panel aspect, follow frame, follow mode), in layout order
/// of their cameras' distance (the widest first).
fn scene_cameras(file: &str) -> Vec<(Camera, f64, String, String)> {
    let mut scenes: Vec<_> = layout_panels(file)
        .into_iter()
        .filter_map(|p| match p {
            Panel::Scene { camera, aspect, follow_tf, follow_mode, .. } => {
                Some((camera, aspect, follow_tf, follow_mode))
            }
            _ => None,
        })
        .collect();
    scenes.sort_by(|a, b| b.0.distance.total_cmp(&a.0.distance));
    scenes
}

#[test]
fn the_3d_camera_frames_the_whole_system_at_every_instant_of_the_month() {
    let topics = read_log(&logs().t1);
    let scenes: Vec<SceneUpdate> =
        topics["/tether/scene"].messages.iter().map(|(_, d)| SceneUpdate::decode(&d[..]).unwrap()).collect();
    assert_eq!(scenes.len(), 124);
    for file in ["foxglove-layout.json", "foxglove-layout.current.json"] {
        let (camera, aspect, follow_tf, mode) = scene_cameras(file).remove(0);
        assert_eq!((follow_tf.as_str(), mode.as_str()), ("site", "follow-none"), "{file}");
        let mut widest: f64 = 0.0;
        for scene in &scenes {
            // Both balloons, labelled with altitude and tension, are in every scene of the month.
            for id in ["top_balloon", "middle_balloon"] {
                let e = scene.entities.iter().find(|e| e.id == id).unwrap();
                assert!(e.texts.iter().any(|t| t.text.ends_with("kgf") && t.text.contains(" m, ")), "{id}");
            }
            for p in scene_points(scene) {
                let (x, y) = project(&camera, aspect, camera.target_offset, p);
                widest = widest.max(x.abs()).max(y.abs());
            }
        }
        assert!(widest <= 0.95, "{file}: a point at {widest} of the half-panel");
        // Not framed so loosely that the system is a speck: it fills most of the panel.
        assert!(widest > 0.7, "{file}: the system uses only {widest} of the half-panel");
    }
}

#[test]
fn the_launch_cameras_follow_the_rising_system_and_frame_its_first_steps() {
    let topics = read_log(&logs().launch);
    let scenes: Vec<(u64, SceneUpdate)> =
        topics["/launch/scene"].messages.iter().map(|(t, d)| (*t, SceneUpdate::decode(&d[..]).unwrap())).collect();
    let views: BTreeMap<u64, [f64; 3]> = topics["/tf"]
        .messages
        .iter()
        .map(|(t, d)| {
            let frames = FrameTransforms::decode(&d[..]).unwrap();
            let v = frames.transforms.iter().find(|f| f.child_frame_id == "ascent_view").unwrap();
            let v = v.translation.unwrap();
            (*t, [v.x, v.y, v.z])
        })
        .collect();
    assert!(scenes.iter().all(|(t, _)| views.contains_key(t)), "a /tf with every scene");
    let steps: Vec<Value> =
        topics["/launch/state"].messages.iter().map(|(_, d)| serde_json::from_slice(d).unwrap()).collect();
    for file in ["foxglove-launch-layout.json", "foxglove-launch-layout.current.json"] {
        let cameras = scene_cameras(file);
        let (whole, aspect, follow_tf, mode) = &cameras[0];
        assert_eq!((follow_tf.as_str(), mode.as_str()), ("ascent_view", "follow-position"), "{file}");
        let mut top_z: f64 = 0.0;
        for (t, scene) in &scenes {
            let o = whole.target_offset;
            let v = views[t];
            let target = [v[0] + o[0], v[1] + o[1], v[2] + o[2]];
            for p in scene_points(scene) {
                let (x, y) = project(whole, *aspect, target, p);
                assert!(x.abs() <= 0.95 && y.abs() <= 0.95, "{file}: {p:?} at ({x:.2}, {y:.2})");
                top_z = top_z.max(p[2]);
            }
        }
        assert!(top_z > 28_000.0, "the ascents reach the target: {top_z}");
        // The low view, fixed on the site, frames every ascent's first steps (top up to 3 km
        // above the winch) and fills at least half of the panel's height with them.
        let (low, aspect, follow_tf, mode) = &cameras[1];
        assert_eq!((follow_tf.as_str(), mode.as_str()), ("site", "follow-none"), "{file}");
        let mut highest: f64 = 0.0;
        for ((_, scene), step) in scenes.iter().zip(&steps) {
            if step["top_altitude_m"].as_f64().unwrap() - 1440.0 > 3_000.0 {
                continue;
            }
            for p in scene_points(scene) {
                let (x, y) = project(low, *aspect, low.target_offset, p);
                assert!(x.abs() <= 0.95 && y.abs() <= 0.95, "{file}: low view: {p:?} at ({x:.2}, {y:.2})");
                highest = highest.max(y);
            }
        }
        assert!(highest > 0.0, "{file}: the first steps reach the low view's upper half: {highest}");
    }
}
