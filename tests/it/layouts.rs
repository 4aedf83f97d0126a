//! What the Foxglove-family viewers make of our logs with the shipped layouts: every JSON Schema a
//! replay or launch log embeds passes the rules of Lichtblick 1.10.8's `parseJsonSchema` (one
//! `type` per property, no `null`, arrays of scalars or objects only), and every panel of every
//! layout in `tools/` (classic and current format) resolves against the decoded messages of real
//! logs written by the CLI: the topic exists with the right schema, a plotted path is a number at
//! every held instant, a sliced path is an array of numbers with one per tether node, and the 3D
//! camera at the layout's settings frames the winch, the whole tether, both balloons and their
//! labels at every instant of the bundled month in a 16:10 panel.

use crate::cli::{scratch, stderr, stratotether};
use foxglove::messages::{FrameTransforms, SceneUpdate};
use foxglove::Decode;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One topic of an MCAP file: schema name and encoding, message encoding, schema bytes, and its
/// messages as (log time, data).
struct Topic {
    schema_name: String,
    schema_encoding: String,
    message_encoding: String,
    schema: Vec<u8>,
    messages: Vec<(u64, Vec<u8>)>,
}

fn read_log(log: &Log) -> BTreeMap<String, Topic> {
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
/// undersized T1 (failed instants) and a day of T1 launches.
struct Logs {
    t1: Log,
    undersized: Log,
    launch: Log,
    ensemble: Log,
}

/// One log, read into memory (its scratch folder is gone once the logs are written).
struct Log {
    /// Where it was written, for messages.
    path: PathBuf,
    bytes: Vec<u8>,
}

fn logs() -> &'static Logs {
    static LOGS: std::sync::OnceLock<Logs> = std::sync::OnceLock::new();
    LOGS.get_or_init(|| {
        let dir = scratch("layouts");
        let logs = Paths {
            t1: dir.join("t1.mcap"),
            undersized: dir.join("undersized.mcap"),
            launch: dir.join("launch.mcap"),
            ensemble: dir.join("ensemble.mcap"),
        };
        for (scenario, out) in [("scenarios/t1.toml", &logs.t1), ("scenarios/t1-undersized.toml", &logs.undersized)] {
            let o = stratotether(&["replay", scenario, "-o", out.to_str().unwrap(), "--quiet"]);
            assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        }
        let o = stratotether(&[
            "launch",
            "scenarios/t1.toml",
            "--from",
            "2019-07-10T00:00Z",
            "--to",
            "2019-07-10T18:00Z",
            "--mcap",
            logs.launch.to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let ensemble = logs.ensemble.to_str().unwrap();
        let wind = "tests/data/era5/euroc-ensemble.nc";
        let o = stratotether(&["replay", "scenarios/euroc.toml", "--wind", wind, "--members", "all", "-o", ensemble]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let read = |path: PathBuf| Log { bytes: std::fs::read(&path).unwrap(), path };
        Logs {
            t1: read(logs.t1),
            undersized: read(logs.undersized),
            launch: read(logs.launch),
            ensemble: read(logs.ensemble),
        }
    })
}

/// Where [`logs`] writes them.
struct Paths {
    t1: PathBuf,
    undersized: PathBuf,
    launch: PathBuf,
    ensemble: PathBuf,
}

#[test]
fn every_embedded_json_schema_parses_in_lichtblick_and_messages_omit_absent_values() {
    let l = logs();
    let mut json_topics = 0;
    for path in [&l.t1, &l.undersized, &l.launch, &l.ensemble] {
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
    assert_eq!(json_topics, 3 + 3 + 2 + 2, "3 JSON topics per replay, 2 in the launch log, 2 in the ensemble log");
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
    Plot { time: bool, ys: Vec<String>, x: Option<String>, methods: Vec<Option<String>> },
    Scene { topic: String, camera: Camera, follow_tf: String, follow_mode: String },
    Log { topic: String },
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

fn plot(config: &Value, title_key: Option<&str>) -> Panel {
    if let Some(key) = title_key {
        assert!(config[key].is_string(), "a Plot panel without {key}");
        assert!(config.get("title").is_none(), "`title` is not a Plot config key");
    }
    let paths = config["paths"].as_array().unwrap();
    let axis = config["xAxisVal"].as_str().unwrap();
    assert!(axis == "timestamp" || axis == "currentCustom", "xAxisVal {axis}");
    Panel::Plot {
        time: axis == "timestamp",
        ys: paths.iter().map(|p| p["value"].as_str().unwrap().to_string()).collect(),
        x: config["xAxisPath"]["value"].as_str().map(String::from),
        methods: paths.iter().map(|p| p["timestampMethod"].as_str().map(String::from)).collect(),
    }
}

fn classic_panels(layout: &Value) -> Vec<Panel> {
    let mut panels = vec![];
    for (id, c) in layout["configById"].as_object().unwrap() {
        let s = |k: &str| c[k].as_str().unwrap_or_else(|| panic!("{id}: {k}")).to_string();
        panels.push(match id.split('!').next().unwrap() {
            "Plot" => plot(c, Some("foxglovePanelTitle")),
            "3D" => Panel::Scene {
                topic: c["topics"].as_object().unwrap().keys().next().unwrap().clone(),
                camera: camera(&c["cameraState"]),
                follow_tf: s("followTf"),
                follow_mode: s("followMode"),
            },
            "RosOut" => Panel::Log { topic: s("topicToRender") },
            "RawMessages" => Panel::Raw { topic: s("topicPath") },
            other => panic!("{id}: panel type {other} not checked"),
        });
    }
    panels
}

fn current_panels(content: &Value, panels: &mut Vec<Panel>) {
    match content["type"].as_str().unwrap() {
        "split" => content["items"].as_array().unwrap().iter().for_each(|i| current_panels(&i["content"], panels)),
        "panel" => {
            let c = &content["config"];
            let s = |k: &str| c[k].as_str().unwrap().to_string();
            assert!(content["title"].is_string(), "a panel without a title");
            panels.push(match content["panelType"].as_str().unwrap() {
                "Plot" => plot(c, None),
                "ThreeDee" => Panel::Scene {
                    topic: c["topics"].as_object().unwrap().keys().next().unwrap().clone(),
                    camera: camera(&c["cameraState"]),
                    follow_tf: s("followTf"),
                    follow_mode: s("followMode"),
                },
                "Log" => Panel::Log { topic: s("topicToRender") },
                "RawMessages" => Panel::Raw { topic: s("topicPath") },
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
        current_panels(&layout["content"], &mut panels);
        panels
    }
}

/// The message-path subset the layouts use: `/topic.field` or `/topic.field[:]` (nested fields
/// allowed); anything else fails, so that a layout cannot use syntax this test does not check.
fn message_path(path: &str) -> (String, Vec<String>, bool) {
    assert!(path.starts_with('/'), "{path}");
    let (path, sliced) = path.strip_suffix("[:]").map_or((path, false), |p| (p, true));
    let mut parts = path.split('.');
    let topic = parts.next().unwrap().to_string();
    let fields: Vec<String> = parts.map(String::from).collect();
    assert!(!fields.is_empty(), "{path}: no field");
    for f in &fields {
        assert!(!f.is_empty() && f.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'), "{path}: field {f:?}");
    }
    (topic, fields, sliced)
}

fn field<'a>(message: &'a Value, fields: &[String]) -> Option<&'a Value> {
    fields.iter().try_fold(message, |v, f| v.get(f))
}

/// Fields that need a previous held instant (a rate since it).
const SINCE_PREVIOUS: [&str; 2] = ["payout_rate_m_per_h", "winch_speed_m_per_h"];

/// Checks every panel of `file` against the log at `path`; returns (plots, points) checked.
fn check_layout(file: &str, log: &Log) -> (usize, usize) {
    let (topics, path) = (read_log(log), &log.path);
    let decoded = |topic: &str| -> Vec<Value> {
        let t = topics.get(topic).unwrap_or_else(|| panic!("{file}: topic {topic} is not in {}", path.display()));
        assert_eq!(t.message_encoding, "json", "{file}: {topic} is plotted but not JSON");
        t.messages.iter().map(|(_, d)| serde_json::from_slice(d).unwrap()).collect()
    };
    let held_instants = topics.get("/mission/state").map_or(0, |t| {
        t.messages.iter().filter(|(_, d)| serde_json::from_slice::<Value>(d).unwrap()["status"] == "ok").count()
    });
    let (mut plots, mut points) = (0, 0);
    for panel in layout_panels(file) {
        match panel {
            Panel::Plot { time: true, ys, methods, .. } => {
                plots += 1;
                for (y, method) in ys.iter().zip(&methods) {
                    assert_eq!(method.as_deref(), Some("receiveTime"), "{file}: {y}: the log time is the valid time");
                    let (topic, fields, sliced) = message_path(y);
                    assert!(!sliced, "{file}: {y}: a time plot of an array");
                    let messages = decoded(&topic);
                    let held: Vec<bool> = messages.iter().map(|m| m.get("status").is_none_or(|s| s == "ok")).collect();
                    // Held instants that must have a point (a rate also needs a held predecessor).
                    let since_previous = SINCE_PREVIOUS.contains(&fields[0].as_str());
                    let must: Vec<bool> =
                        (0..held.len()).map(|k| held[k] && (!since_previous || (k > 0 && held[k - 1]))).collect();
                    let numeric: Vec<bool> =
                        messages.iter().map(|m| field(m, &fields).is_some_and(Value::is_number)).collect();
                    assert!(must.iter().any(|m| *m), "{file}: {y}: nothing held");
                    for (k, (m, n)) in must.iter().zip(&numeric).enumerate() {
                        assert!(!m || *n, "{file}: {y}: no point at held instant {k}");
                    }
                    points += must.iter().filter(|m| **m).count();
                }
            }
            Panel::Plot { time: false, ys, x, .. } => {
                plots += 1;
                let x = x.unwrap_or_else(|| panic!("{file}: an X-Y plot without xAxisPath"));
                let (x_topic, x_fields, x_sliced) = message_path(&x);
                assert!(x_sliced, "{file}: {x}: a currentCustom x axis must slice an array");
                let messages = decoded(&x_topic);
                for y in &ys {
                    let (topic, fields, sliced) = message_path(y);
                    assert!(sliced && topic == x_topic, "{file}: {y} against {x}");
                    let mut non_empty = 0;
                    for m in &messages {
                        let xs = field(m, &x_fields)
                            .and_then(Value::as_array)
                            .unwrap_or_else(|| panic!("{x}: not an array"));
                        let vs =
                            field(m, &fields).and_then(Value::as_array).unwrap_or_else(|| panic!("{y}: not an array"));
                        assert_eq!(xs.len(), vs.len(), "{file}: {y} against {x}: one y per x");
                        assert!(xs.iter().chain(vs).all(Value::is_number), "{file}: {y}: numbers");
                        non_empty += usize::from(xs.len() > 1);
                        points += xs.len();
                    }
                    // Every held instant's profile has its nodes; a failed one has none.
                    let expected = if x_topic == "/tether/profile" { held_instants } else { messages.len() };
                    assert_eq!(non_empty, expected, "{file}: {y}: a profile at every held instant");
                }
            }
            Panel::Scene { topic, .. } => {
                let t = topics.get(&topic).unwrap_or_else(|| panic!("{file}: 3D topic {topic} absent"));
                assert_eq!(t.schema_name, "foxglove.SceneUpdate", "{file}: {topic}");
                assert!(!t.messages.is_empty());
            }
            Panel::Log { topic } => {
                let t = topics.get(&topic).unwrap_or_else(|| panic!("{file}: log topic {topic} absent"));
                assert_eq!(t.schema_name, "foxglove.Log", "{file}: {topic}");
            }
            Panel::Raw { topic } => assert!(topics.contains_key(&topic), "{file}: raw topic {topic} absent"),
        }
    }
    (plots, points)
}

#[test]
fn every_panel_of_every_layout_reads_fields_the_logs_write() {
    let l = logs();
    for file in ["foxglove-layout.json", "foxglove-layout.current.json"] {
        let (plots, points) = check_layout(file, &l.t1);
        assert_eq!(plots, 11, "{file}: 8 time plots and 3 tether profiles");
        // 124 instants: 13 series at every instant (among them both balloons' helium and
        // overpressure, nested in `top_balloon` / `middle_balloon`), 2 from the second one on, and every node of
        // every instant's tether in each of the 3 profile plots.
        let nodes: usize = read_log(&l.t1)["/tether/profile"]
            .messages
            .iter()
            .map(|(_, d)| serde_json::from_slice::<Value>(d).unwrap()["altitude_m"].as_array().unwrap().len())
            .sum();
        assert!(nodes > 124 * 20, "{nodes} nodes");
        assert_eq!(points, 13 * 124 + 2 * 123 + 3 * nodes, "{file}");
        check_layout(file, &l.undersized);
    }
    for file in ["foxglove-launch-layout.json", "foxglove-launch-layout.current.json"] {
        let (plots, _) = check_layout(file, &l.launch);
        assert_eq!(plots, 3, "{file}");
    }
    for file in ["foxglove-ensemble-layout.json", "foxglove-ensemble-layout.current.json"] {
        // 4 bands of median, min and max, and held beside members, at each of the 3 instants.
        assert_eq!(check_layout(file, &l.ensemble), (5, (4 * 3 + 2) * 3), "{file}");
    }
    // The bundled month flags what an operator wants to see.
    let events = &read_log(&l.t1)["/events"].messages;
    let texts: Vec<String> =
        events.iter().map(|(_, d)| foxglove::messages::Log::decode(&d[..]).unwrap().message).collect();
    for kind in ["K_SF", "θ(h_gnd)", "winch"] {
        assert!(texts.iter().any(|t| t.contains(kind)), "no {kind} event: {texts:?}");
    }
    let undersized = &read_log(&l.undersized)["/events"].messages;
    let errors = undersized
        .iter()
        .filter(|(_, d)| {
            foxglove::messages::Log::decode(&d[..]).unwrap().level == foxglove::messages::log::Level::Error as i32
        })
        .count();
    assert_eq!(errors, 3, "one error event per failed instant");
}

/// Where a point of the site frame lands on a 16:10 panel seen by `camera` around `target`, as
/// (x, y) in [-1, 1] when in view: the 3D panel's camera placement (three.js spherical
/// coordinates of (distance, phi, -thetaOffset) turned z-up, looking at the target, horizon level,
/// vertical field of view fovy).
fn project(camera: &Camera, target: [f64; 3], p: [f64; 3]) -> (f64, f64) {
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
    (dot(v, right) / (depth * tan_v * 16.0 / 10.0), dot(v, up) / (depth * tan_v))
}

/// The points a viewer must see in one scene: tether nodes, balloon tops and bottoms, labels, winch.
fn scene_points(scene: &SceneUpdate) -> Vec<[f64; 3]> {
    let mut points = vec![];
    for e in &scene.entities {
        for l in &e.lines {
            points.extend(l.points.iter().map(|p| [p.x, p.y, p.z]));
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

fn scene_camera(file: &str) -> (Camera, String, String) {
    layout_panels(file)
        .into_iter()
        .find_map(|p| match p {
            Panel::Scene { camera, follow_tf, follow_mode, .. } => Some((camera, follow_tf, follow_mode)),
            _ => None,
        })
        .unwrap()
}

#[test]
fn the_3d_camera_frames_the_whole_system_at_every_instant_of_the_month() {
    let topics = read_log(&logs().t1);
    let scenes: Vec<SceneUpdate> =
        topics["/tether/scene"].messages.iter().map(|(_, d)| SceneUpdate::decode(&d[..]).unwrap()).collect();
    assert_eq!(scenes.len(), 124);
    for file in ["foxglove-layout.json", "foxglove-layout.current.json"] {
        let (camera, follow_tf, mode) = scene_camera(file);
        assert_eq!((follow_tf.as_str(), mode.as_str()), ("site", "follow-none"), "{file}");
        let mut widest: f64 = 0.0;
        for scene in &scenes {
            // Both balloons, labelled with altitude and tension, are in every scene of the month.
            for id in ["top_balloon", "middle_balloon"] {
                let e = scene.entities.iter().find(|e| e.id == id).unwrap();
                assert!(e.texts.iter().any(|t| t.text.ends_with("kgf") && t.text.contains(" m, ")), "{id}");
            }
            for p in scene_points(scene) {
                let (x, y) = project(&camera, camera.target_offset, p);
                widest = widest.max(x.abs()).max(y.abs());
            }
        }
        assert!(widest <= 0.95, "{file}: a point at {widest} of the half-panel");
        // Not framed so loosely that the system is a speck: it fills most of the panel.
        assert!(widest > 0.7, "{file}: the system uses only {widest} of the half-panel");
    }
}

#[test]
fn the_launch_camera_follows_the_rising_system() {
    let topics = read_log(&logs().launch);
    let scenes = &topics["/launch/scene"].messages;
    let tf = &topics["/tf"].messages;
    assert_eq!(scenes.len(), tf.len());
    for file in ["foxglove-launch-layout.json", "foxglove-launch-layout.current.json"] {
        let (camera, follow_tf, mode) = scene_camera(file);
        assert_eq!((follow_tf.as_str(), mode.as_str()), ("ascent_view", "follow-position"), "{file}");
        let mut top_z: f64 = 0.0;
        for ((_, s), (_, t)) in scenes.iter().zip(tf) {
            let scene = SceneUpdate::decode(&s[..]).unwrap();
            let frames = FrameTransforms::decode(&t[..]).unwrap();
            let view = frames.transforms.iter().find(|f| f.child_frame_id == "ascent_view").unwrap();
            let v = view.translation.unwrap();
            let o = camera.target_offset;
            let target = [v.x + o[0], v.y + o[1], v.z + o[2]];
            for p in scene_points(&scene) {
                let (x, y) = project(&camera, target, p);
                assert!(x.abs() <= 0.95 && y.abs() <= 0.95, "{file}: {p:?} at ({x:.2}, {y:.2})");
                top_z = top_z.max(p[2]);
            }
        }
        assert!(top_z > 28_000.0, "the ascents reach the target: {top_z}");
    }
}
