//! What the logs draw for the 3D panel, shared by every scene: the frames, the tether as a line
//! strip coloured by tension, the balloons, the winch, labels, and the `foxglove.Log` of an event.
//!
//! Every scene is drawn in the `site` frame (ENU at the winch, z up from the ground), which `/tf`
//! places in `world` (ENU, z from mean sea level). The tether's colour is its tension as a fraction
//! of the allowable F_break/K_SF_design ([`tension_color`]); a balloon is a sphere of its gas
//! volume's diameter, flattened to 0.6 of it in height as a stratospheric balloon is, resting on
//! the point where it pulls the tether.

use super::sink::timestamp;
use crate::mission::events::EventLevel;
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::balloon::diameter_m;
use crate::physics::equilibrium::{Solution, TetherSystem};
use foxglove::messages::{
    line_primitive, log, scene_entity_deletion, Color, CubePrimitive, FrameTransform, KeyValuePair, LinePrimitive, Log,
    Point3, Pose, Quaternion, SceneEntity, SceneEntityDeletion, SceneUpdate, SpherePrimitive, TextPrimitive, Vector3,
};

/// The frame the scene is drawn in: ENU at the winch, z up from the ground.
pub const SITE_FRAME: &str = "site";
/// Its parent: ENU with z from mean sea level.
pub const WORLD_FRAME: &str = "world";

/// The `/tf` transform of `child` in `parent` at `ns`: a translation, m (ENU), no rotation.
pub fn frame(parent: &str, child: &str, translation_m: [f64; 3], ns: u64) -> FrameTransform {
    let [x, y, z] = translation_m;
    FrameTransform {
        timestamp: Some(timestamp(ns)),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: Some(Vector3 { x, y, z }),
        rotation: Some(Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }),
    }
}

pub(crate) fn color(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// The tether's colour scale: (fraction of the allowable tension F_break/K_SF_design, r, g, b),
/// linear between stops, clamped outside: blue up to 50 %, green at 75 %, yellow at 90 %, red at
/// and above 100 % (the README states the same).
pub const TENSION_COLOUR_STOPS: [(f64, f64, f64, f64); 4] =
    [(0.5, 0.1, 0.3, 1.0), (0.75, 0.1, 0.85, 0.2), (0.9, 1.0, 0.9, 0.1), (1.0, 1.0, 0.1, 0.1)];

/// The colour of a tether node at `fraction` of the allowable tension, on [`TENSION_COLOUR_STOPS`].
pub fn tension_color(fraction: f64) -> Color {
    let stops = &TENSION_COLOUR_STOPS;
    let (first, last) = (stops[0], stops[stops.len() - 1]);
    if fraction.is_nan() || fraction <= first.0 {
        return color(first.1, first.2, first.3, 1.0);
    }
    if fraction >= last.0 {
        return color(last.1, last.2, last.3, 1.0);
    }
    let k = stops.windows(2).position(|w| fraction < w[1].0).unwrap_or(stops.len() - 2);
    let (a, b) = (stops[k], stops[k + 1]);
    let t = (fraction - a.0) / (b.0 - a.0);
    color(a.1 + t * (b.1 - a.1), a.2 + t * (b.2 - a.2), a.3 + t * (b.3 - a.3), 1.0)
}

/// A scale-invariant label `text` at `(x, y, z)` in the site frame.
pub(crate) fn label(text: String, x: f64, y: f64, z: f64) -> TextPrimitive {
    TextPrimitive {
        pose: Some(pose(x, y, z)),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: Some(color(1.0, 1.0, 0.85, 1.0)),
        text,
    }
}

pub(crate) fn pose(x: f64, y: f64, z: f64) -> Pose {
    Pose { position: Some(Vector3 { x, y, z }), orientation: Some(Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }) }
}

pub(crate) fn entity(id: &str, ns: u64) -> SceneEntity {
    SceneEntity { timestamp: Some(timestamp(ns)), frame_id: SITE_FRAME.into(), id: id.into(), ..Default::default() }
}

/// Screen size of a balloon's marker, px: seen at any camera distance (T1's 108 m top balloon is
/// 2 px wide from the replay layout's 42 km).
pub const BALLOON_MARKER_PX: f64 = 16.0;
/// Screen size of the winch's marker, px.
pub const WINCH_MARKER_PX: f64 = 12.0;

/// A dot of `size_px` on the screen at `(x, y, z)`, whatever the camera's distance: a
/// scale-invariant line 1 cm long, as thick as the dot.
pub(crate) fn marker(x: f64, y: f64, z: f64, size_px: f64, c: Color) -> LinePrimitive {
    LinePrimitive {
        r#type: line_primitive::Type::LineList as i32,
        pose: Some(pose(x, y, z)),
        thickness: size_px,
        scale_invariant: true,
        points: vec![Point3 { x: 0.0, y: 0.0, z: 0.0 }, Point3 { x: 0.0, y: 0.0, z: 0.01 }],
        color: Some(c),
        colors: vec![],
        indices: vec![],
    }
}

/// The winch: a grey 100 m cube on the ground at the site's origin, and a marker of
/// [`WINCH_MARKER_PX`] on it.
pub(crate) fn winch_entity(ns: u64) -> SceneEntity {
    let mut winch = entity("winch", ns);
    let grey = color(0.55, 0.55, 0.55, 1.0);
    winch.cubes.push(CubePrimitive {
        pose: Some(pose(0.0, 0.0, 50.0)),
        size: Some(Vector3 { x: 100.0, y: 100.0, z: 100.0 }),
        color: Some(grey),
    });
    winch.lines.push(marker(0.0, 0.0, 0.0, WINCH_MARKER_PX, grey));
    winch
        .metadata
        .push(KeyValuePair { key: "size_m".into(), value: "100 (drawn; the winch itself is not modelled)".into() });
    winch
}

/// The tether: a scale-invariant line strip through `points` (site frame, m) with a colour per
/// point.
pub(crate) fn tether_entity(points: Vec<Point3>, colors: Vec<Color>, ns: u64) -> SceneEntity {
    let mut tether = entity("tether", ns);
    tether.lines.push(LinePrimitive {
        r#type: line_primitive::Type::LineStrip as i32,
        pose: Some(pose(0.0, 0.0, 0.0)),
        thickness: 3.0,
        scale_invariant: true,
        points,
        color: None,
        colors,
        indices: vec![],
    });
    tether
}

/// A balloon to draw: where it pulls the tether and how large its gas is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BalloonDrawing<'a> {
    /// Entity id.
    pub id: &'a str,
    /// Its name in the label (`top`, `middle`).
    pub name: &'a str,
    /// Diameter of the gas volume, m.
    pub diameter_m: f64,
    /// East of the winch, m.
    pub east_m: f64,
    /// North of the winch, m.
    pub north_m: f64,
    /// Altitude above mean sea level, m.
    pub altitude_m: f64,
    /// Tether tension where it pulls, kgf (in the label).
    pub tension_kgf: f64,
}

/// `value` rounded to a whole number with thousands separators (`30,000`): the labels of every
/// scene, so without the float formatting of [`crate::numerics::text::grouped`] (a quarter of a
/// launch log's scene encoding).
fn thousands(value: f64) -> String {
    let digits = (value.round() as i64).unsigned_abs().to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3 + 1);
    if value.round() < 0.0 {
        out.push('-');
    }
    crate::numerics::text::push_grouped_digits(&digits, &mut out);
    out
}

/// A balloon: a sphere of its true size resting on its tether point, a marker of
/// [`BALLOON_MARKER_PX`] at its centre so that it is seen at any distance, and a label of its
/// altitude and tension beside the marker (the label is centred on its point, so it is padded on
/// the left by its own width: the text starts just right of the marker and never hides it). The
/// true size is on the entity's metadata (`diameter_m`, `height_m`).
pub(crate) fn balloon_entity(b: &BalloonDrawing<'_>, ground_altitude_m: f64, ns: u64) -> SceneEntity {
    let (d, x, y) = (b.diameter_m, b.east_m, b.north_m);
    let z = b.altitude_m - ground_altitude_m;
    let centre = z + 0.3 * d;
    let white = color(0.95, 0.95, 0.9, 0.9);
    let mut e = entity(b.id, ns);
    e.spheres.push(SpherePrimitive {
        pose: Some(pose(x, y, centre)),
        size: Some(Vector3 { x: d, y: d, z: 0.6 * d }),
        color: Some(white),
    });
    e.lines.push(marker(x, y, centre, BALLOON_MARKER_PX, color(0.95, 0.95, 0.9, 1.0)));
    let text = format!("{} {} m, {} kgf", b.name, thousands(b.altitude_m), thousands(b.tension_kgf));
    let padded = format!("{}{text}", " ".repeat(text.chars().count() + 10));
    e.texts.push(label(padded, x, y, centre));
    // The true size (the label has the altitude and tension): a selected balloon shows it.
    for (key, value) in [("diameter_m", format!("{d:.1}")), ("height_m", format!("{:.1}", 0.6 * d))] {
        e.metadata.push(KeyValuePair { key: key.into(), value });
    }
    e
}

/// An `/events` message at `ns`.
pub(crate) fn event_log(level: EventLevel, message: String, ns: u64) -> Log {
    let level = match level {
        EventLevel::Info => log::Level::Info,
        EventLevel::Warning => log::Level::Warning,
        EventLevel::Error => log::Level::Error,
    };
    Log {
        timestamp: Some(timestamp(ns)),
        level: level as i32,
        message,
        name: "stratotether".into(),
        file: String::new(),
        line: 0,
    }
}

/// Characters a line of the failure text holds: a failure explained in full (`t1-undersized`'s:
/// 126 characters) then fits a 3D panel half a screen wide at its 18 px font, in three lines.
const STATUS_LINE_CHARS: usize = 44;

/// `text` broken into lines of at most `width` characters at its spaces (a longer word keeps its
/// own line).
fn wrapped(text: &str, width: usize) -> String {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines.join("\n")
}

/// The scene of one equilibrium in the site frame: the tether as a line strip coloured by tension
/// (as a fraction of F_break/K_SF_design, or of its own maximum), the balloons as spheres of their
/// gas volume's diameter and height (slack balloons are smaller), the winch. Without a solution:
/// `failure_text`, and deletions of the tether and balloons.
pub fn tether_scene(
    solution: Option<&Solution>,
    system: &TetherSystem,
    ground_altitude_m: f64,
    design_safety_factor: Option<f64>,
    ns: u64,
    failure_text: &str,
) -> SceneUpdate {
    let winch = winch_entity(ns);
    let delete = |id: &str| SceneEntityDeletion {
        timestamp: Some(timestamp(ns)),
        r#type: scene_entity_deletion::Type::MatchingId as i32,
        id: id.into(),
    };
    let Some(solution) = solution else {
        let mut status = entity("status", ns);
        status.texts.push(TextPrimitive {
            pose: Some(pose(0.0, 0.0, 8_000.0)),
            billboard: true,
            font_size: 18.0,
            scale_invariant: true,
            color: Some(color(1.0, 0.2, 0.2, 1.0)),
            text: wrapped(failure_text, STATUS_LINE_CHARS),
        });
        let deletions = ["tether", "top_balloon", "middle_balloon"].iter().map(|id| delete(id)).collect();
        return SceneUpdate { deletions, entities: vec![winch, status] };
    };
    let allowed_n = design_safety_factor.map_or(solution.max_tension_n, |k| solution.breaking_force_n / k);
    let points = solution
        .nodes
        .iter()
        .map(|n| Point3 { x: n.position_enu_m.x, y: n.position_enu_m.y, z: n.position_enu_m.z - ground_altitude_m })
        .collect();
    let colors = solution.nodes.iter().map(|n| tension_color(n.tension_n.norm() / allowed_n)).collect();
    let mut tether = tether_entity(points, colors, ns);
    tether
        .metadata
        .push(KeyValuePair { key: "max_tension_kgf".into(), value: format!("{:.1}", solution.max_tension_n / G) });
    tether.metadata.push(KeyValuePair {
        key: "colour_scale".into(),
        value: format!(
            "fraction of the allowable {:.0} kgf: blue <= 50 %, green 75 %, yellow 90 %, red >= 100 %",
            allowed_n / G
        ),
    });
    // Tension where the tether meets a balloon: at the node nearest to its altitude.
    let tension_at_kgf = |altitude_m: f64| {
        let nearest = solution
            .nodes
            .iter()
            .min_by(|a, b| (a.position_enu_m.z - altitude_m).abs().total_cmp(&(b.position_enu_m.z - altitude_m).abs()));
        nearest.map_or(0.0, |n| n.tension_n.norm() / G)
    };
    let balloon = |id: &str, name: &str, gas_volume_m3: f64, east_m: f64, north_m: f64, altitude_m: f64| {
        let drawing = BalloonDrawing {
            id,
            name,
            diameter_m: diameter_m(gas_volume_m3),
            east_m,
            north_m,
            altitude_m,
            tension_kgf: tension_at_kgf(altitude_m),
        };
        balloon_entity(&drawing, ground_altitude_m, ns)
    };
    let top = &solution.top_offset_m;
    let top_balloon =
        balloon("top_balloon", "top", solution.top_load.gas_volume_m3, top.x, top.y, solution.top_altitude_m);
    let mut entities = vec![winch, top_balloon];
    let mut deletions = vec![delete("status")];
    match (&solution.middle, system.middle.is_some()) {
        (Some(m), _) => {
            let (x, y) = (m.offset_m.x, m.offset_m.y);
            entities.push(balloon("middle_balloon", "middle", m.load.gas_volume_m3, x, y, m.altitude_m));
        }
        (None, true) => deletions.push(delete("middle_balloon")),
        (None, false) => {}
    }
    entities.push(tether);
    SceneUpdate { deletions, entities }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_group_thousands_as_the_tables_do() {
        for v in [0.0, 7.4, 999.5, 1_000.0, 30_000.0, 4_855.4, 1_234_567.0, -12_345.6, f64::MIN_POSITIVE] {
            assert_eq!(thousands(v), crate::numerics::text::grouped(v, 0), "{v}");
        }
    }

    #[test]
    fn a_failure_text_is_wrapped_at_its_spaces() {
        assert_eq!(
            wrapped("cannot hold: T_z fell to zero at 3,223 m", 16),
            "cannot hold: T_z\nfell to zero at\n3,223 m"
        );
        assert_eq!(wrapped("a verylongword b", 4), "a\nverylongword\nb");
        assert_eq!(wrapped("", 10), "");
    }

    #[test]
    fn the_tension_colour_scale_has_the_stated_stops() {
        let rgb = |f: f64| {
            let c = tension_color(f);
            (c.r, c.g, c.b)
        };
        assert_eq!(rgb(0.2), (0.1, 0.3, 1.0), "blue up to 50 %");
        assert_eq!(rgb(f64::NAN), (0.1, 0.3, 1.0));
        assert_eq!(rgb(0.75), (0.1, 0.85, 0.2), "green at 75 %");
        assert_eq!(rgb(0.9), (1.0, 0.9, 0.1), "yellow at 90 %");
        assert_eq!(rgb(1.0), (1.0, 0.1, 0.1), "red at 100 %");
        assert_eq!(rgb(1.4), (1.0, 0.1, 0.1));
        let (r, g, b) = rgb(0.95);
        assert!((r - 1.0).abs() < 1e-12 && (g - 0.5).abs() < 1e-12 && (b - 0.1).abs() < 1e-12);
    }
}
