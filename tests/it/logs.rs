//! What the logs hold for the viewer beyond the layouts (tests/it/layouts.rs): `/tf` before the
//! first scene and with every scene, the events list whole at every instant, balloons and winch
//! drawn to be seen with their true sizes on the entity, and the launch log's time (one second
//! per 100 m climbed, each ascent before the next profile, its progress marking the step).

use crate::layouts::{logs, read_log, Topic};
use foxglove::messages::{Log, SceneUpdate};
use foxglove::Decode;
use serde_json::Value;
use std::collections::BTreeMap;

fn json(topic: &Topic) -> Vec<(u64, Value)> {
    topic.messages.iter().map(|(t, d)| (*t, serde_json::from_slice(d).unwrap())).collect()
}

/// The topics of a log in the order their messages are written.
fn topic_order(log: &crate::layouts::Log) -> Vec<(String, u64)> {
    mcap::MessageStream::new(&log.bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .map(|m| (m.channel.topic.clone(), m.log_time))
        .collect()
}

#[test]
fn tf_comes_first_and_with_every_scene() {
    let l = logs();
    for (path, scene) in [(&l.t1, "/tether/scene"), (&l.launch, "/launch/scene"), (&l.simulate, "/tether/scene")] {
        let order = topic_order(path);
        assert_eq!(order[0].0, "/tf", "{}: the first message places the site frame", path.path.display());
        // Every scene has a /tf at its log time written before it.
        let mut tf_at = std::collections::BTreeSet::new();
        for (topic, t) in &order {
            if topic == "/tf" {
                tf_at.insert(*t);
            } else if topic == scene {
                assert!(tf_at.contains(t), "{}: a scene at {t} before its /tf", path.path.display());
            }
        }
    }
}

#[test]
fn the_events_list_holds_every_event_up_to_each_instant() {
    let l = logs();
    for path in [&l.t1, &l.undersized, &l.simulate] {
        let topics = read_log(path);
        let events: Vec<(u64, Log)> =
            topics["/events"].messages.iter().map(|(t, d)| (*t, Log::decode(&d[..]).unwrap())).collect();
        let lists = json(&topics["/events/list"]);
        assert_eq!(lists[0].0, topics["/tf"].messages[0].0, "a list from the first instant on");
        // At every instant the latest list (what a viewer shows after a seek) is every event so far.
        let instants: Vec<u64> = topics["/tf"].messages.iter().map(|(t, _)| *t).collect();
        for t in instants {
            let (_, list) = lists.iter().rev().find(|(lt, _)| *lt <= t).unwrap();
            let so_far: Vec<&Log> = events.iter().filter(|(et, _)| *et <= t).map(|(_, e)| e).collect();
            assert_eq!(list["count"], so_far.len(), "{}: at {t}", path.path.display());
            let rows = list["events"].as_array().unwrap();
            for (row, e) in rows.iter().zip(&so_far) {
                let text = format!("{}: {}", row["time"].as_str().unwrap(), row["event"].as_str().unwrap());
                assert_eq!(text, e.message);
            }
        }
        // A list only at the first instant and where something happened.
        assert!(lists.len() <= 1 + events.len());
    }
    let t1 = read_log(&l.t1);
    let last = json(&t1["/events/list"]).pop().unwrap().1;
    assert_eq!(last["count"], 14, "the bundled month's events (ARCHITECTURE.md lists them)");
    let levels: BTreeMap<String, usize> =
        last["events"].as_array().unwrap().iter().fold(BTreeMap::new(), |mut m, r| {
            *m.entry(r["level"].as_str().unwrap().to_string()).or_default() += 1;
            m
        });
    assert_eq!(levels, BTreeMap::from([("info".into(), 7), ("warning".into(), 7)]));
    for kind in ["K_SF", "θ(h_gnd)", "winch"] {
        assert!(last["events"].as_array().unwrap().iter().any(|r| r["event"].as_str().unwrap().contains(kind)));
    }
    let undersized = json(&read_log(&l.undersized)["/events/list"]).pop().unwrap().1;
    let errors = undersized["events"].as_array().unwrap().iter().filter(|r| r["level"] == "error").count();
    assert_eq!(errors, 3, "one error where each failure starts");
}

#[test]
fn balloons_and_winch_have_markers_seen_at_any_distance_and_their_true_sizes() {
    let topics = read_log(&logs().t1);
    let scene = SceneUpdate::decode(&topics["/tether/scene"].messages[0].1[..]).unwrap();
    for id in ["top_balloon", "middle_balloon", "winch"] {
        let e = scene.entities.iter().find(|e| e.id == id).unwrap();
        let marker = e.lines.iter().find(|l| l.scale_invariant && l.thickness >= 12.0).expect("a marker");
        assert_eq!(marker.points.len(), 2, "{id}");
        let p = marker.pose.unwrap().position.unwrap();
        if id != "winch" {
            let sphere = e.spheres[0];
            let c = sphere.pose.unwrap().position.unwrap();
            assert_eq!((p.x, p.y, p.z), (c.x, c.y, c.z), "{id}: the marker at the sphere's centre");
            let meta: BTreeMap<&str, &str> = e.metadata.iter().map(|k| (k.key.as_str(), k.value.as_str())).collect();
            let d: f64 = meta["diameter_m"].parse().unwrap();
            assert!((d - sphere.size.unwrap().x).abs() < 0.05, "{id}: the true size on the metadata");
            // The label starts right of the marker: padded on its left by its own width.
            let text = &e.texts[0].text;
            let shown = text.trim_start();
            assert!(text.len() - shown.len() > shown.chars().count(), "{id}: {text:?}");
        }
    }
    let top = scene.entities.iter().find(|e| e.id == "top_balloon").unwrap();
    assert!(top.texts[0].text.trim_start().starts_with("top 30,000 m, "), "{:?}", top.texts[0].text);
}

#[test]
fn the_launch_log_spends_a_second_per_100_m_and_marks_each_step_on_its_ascent() {
    let topics = read_log(&logs().launch);
    let ascents = json(&topics["/launch/ascent"]);
    let steps = json(&topics["/launch/state"]);
    let progress = json(&topics["/launch/progress"]);
    assert_eq!(ascents.len(), 4, "2019-07-10, four profiles six hours apart");
    for (k, (start, ascent)) in ascents.iter().enumerate() {
        let altitudes: Vec<f64> =
            ascent["top_altitude_m"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let mine: Vec<&(u64, Value)> =
            steps.iter().filter(|(_, s)| s["profile_time"] == ascent["profile_time"]).collect();
        assert_eq!(mine.len(), altitudes.len());
        for ((t, s), a) in mine.iter().zip(&altitudes) {
            let expected_s = (a - altitudes[0]) / 100.0;
            assert!(((t - start) as f64 / 1e9 - expected_s).abs() < 1e-6, "{s}");
        }
        let duration = ascent["duration_s"].as_f64().unwrap();
        assert!((duration - (altitudes.last().unwrap() - altitudes[0]) / 100.0).abs() < 1e-6);
        assert!(duration > 250.0, "long enough to scrub in a one-profile log: {duration} s");
        if let Some((next, _)) = ascents.get(k + 1) {
            assert!(start + (duration * 1e9) as u64 <= *next, "ascents overlap");
        }
        assert!((ascent["elapsed_days"].as_f64().unwrap() - 0.25 * k as f64).abs() < 1e-12);
        let peak = ascent["peak_tension_kgf"].as_f64().unwrap();
        let most =
            ascent["max_tension_kgf"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).fold(0.0, f64::max);
        assert!(peak >= most - 1e-6, "the located peak is at least the largest step: {peak} {most}");
    }
    // Between ascents the view holds still: the last step's frame again 1 ms before the next
    // profile (a viewer that preloads /tf interpolates between two transforms).
    let views: Vec<(u64, f64)> = topics["/tf"]
        .messages
        .iter()
        .map(|(t, d)| {
            let frames = foxglove::messages::FrameTransforms::decode(&d[..]).unwrap();
            (*t, frames.transforms.iter().find(|f| f.child_frame_id == "ascent_view").unwrap().translation.unwrap().z)
        })
        .collect();
    for pair in ascents.windows(2) {
        let next = pair[1].0;
        let held = views.iter().find(|(t, _)| *t == next - 1_000_000).expect("a held view");
        let last = views.iter().rfind(|(t, _)| *t < next - 1_000_000).unwrap();
        assert_eq!(held.1, last.1);
    }
    // The progress: the ascent up to each step, the steps ahead NaN, as long as the ascent.
    for ((t, p), (ts, s)) in progress.iter().zip(&steps) {
        assert_eq!(t, ts);
        let so_far = p["max_tension_so_far_kgf"].as_array().unwrap();
        let step = s["step"].as_u64().unwrap() as usize;
        assert_eq!(so_far.len() as u64, s["steps"].as_u64().unwrap());
        for (j, v) in so_far.iter().enumerate() {
            let v = v.as_str().unwrap();
            if j < step {
                let shown: f64 = v.parse().unwrap();
                if j + 1 == step {
                    assert!((shown - s["max_tension_kgf"].as_f64().unwrap()).abs() <= 0.05, "the current step");
                }
            } else {
                assert_eq!(v, "NaN");
            }
        }
    }
}
