//! The flat, unit-suffixed view of one replay instant and of its profiles, shared by the MCAP
//! JSON channels, the CSV log and the command line's JSON output. An absent value (a failed instant has no
//! tension, the first instant no winch rate) is never NaN: it is an empty CSV cell, `null` in
//! the JSON output, and left out of the MCAP JSON messages, whose JSON Schemas (derived from these
//! types by [`super::json::viewer_schema`]) give every field a single type, as the
//! Foxglove-family viewers require.

use super::json::JsonObject;
use crate::mission::events::EventThresholds;
use crate::mission::replay::InstantRecord;
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::wind::{wind_direction_deg, WindProfile};
use crate::weather::time::utc_rfc3339;
use schemars::JsonSchema;
use serde::Serialize;

/// Every scalar of one instant (`/mission/state`, one CSV row).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct MissionState {
    /// Valid time of the wind profile, RFC 3339 UTC.
    pub time: String,
    /// Position in the series, from 0.
    pub index: u64,
    /// `ok` or `failed`.
    pub status: String,
    /// Machine-readable failure reason, if failed.
    pub failure_reason: Option<String>,
    /// Failure explained, if failed.
    pub failure_message: Option<String>,
    /// Altitude of the failure, m.
    pub failure_altitude_m: Option<f64>,
    /// Days since the first instant.
    pub elapsed_days: f64,
    /// Tether paid out, m.
    pub tether_length_m: Option<f64>,
    /// Tether paid out since the previous instant, m (negative: reeled in).
    pub payout_m: Option<f64>,
    /// Winch speed since the previous instant, m/h.
    pub payout_rate_m_per_h: Option<f64>,
    /// Largest tension, N.
    pub max_tension_n: Option<f64>,
    /// Largest tension, kgf.
    pub max_tension_kgf: Option<f64>,
    /// Altitude of the largest tension, m.
    pub max_tension_altitude_m: Option<f64>,
    /// Arc length below the top of the largest tension, m.
    pub max_tension_arc_length_m: Option<f64>,
    /// Tether safety factor.
    pub ksf: Option<f64>,
    /// Ground angle θ(h_gnd), degrees.
    pub theta_ground_deg: Option<f64>,
    /// Tension at the winch, east component, N.
    pub ground_tension_east_n: Option<f64>,
    /// Tension at the winch, north component, N.
    pub ground_tension_north_n: Option<f64>,
    /// Tension at the winch, up component, N.
    pub ground_tension_up_n: Option<f64>,
    /// Middle balloon altitude, m.
    pub middle_altitude_m: Option<f64>,
    /// Top balloon east of the winch, m.
    pub top_offset_east_m: Option<f64>,
    /// Top balloon north of the winch, m.
    pub top_offset_north_m: Option<f64>,
    /// Middle balloon east of the winch, m.
    pub middle_offset_east_m: Option<f64>,
    /// Middle balloon north of the winch, m.
    pub middle_offset_north_m: Option<f64>,
    /// Top balloon helium, kg.
    pub top_helium_kg: f64,
    /// Middle balloon helium, kg.
    pub middle_helium_kg: Option<f64>,
    /// Top balloon net static lift at the target altitude, N.
    pub top_net_lift_n: f64,
    /// Middle balloon net static lift where it flies, N.
    pub middle_net_lift_n: Option<f64>,
    /// Solar elevation at the site, degrees (null without the site's position).
    pub sun_elevation_deg: Option<f64>,
    /// The top balloon's helium account and gas state.
    pub top_balloon: BalloonGasState,
    /// The middle balloon's helium account and gas state (null for a single balloon).
    pub middle_balloon: Option<BalloonGasState>,
}

/// One balloon's helium and gas at one instant: filled = helium + leaked + vented.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct BalloonGasState {
    /// Gas model, `superpressure` or `zero-pressure`.
    pub gas: String,
    /// Altitude, m (null: the middle balloon of an instant that cannot hold).
    pub altitude_m: Option<f64>,
    /// Helium inside, kg.
    pub helium_kg: f64,
    /// Helium leaked since the first instant, kg.
    pub leaked_kg: f64,
    /// Helium vented since the first instant, kg.
    pub vented_kg: f64,
    /// Helium vented at this instant, kg.
    pub vented_now_kg: f64,
    /// Gas volume over design volume.
    pub fill_fraction: Option<f64>,
    /// Overpressure of the gas over the air, Pa.
    pub superpressure_pa: Option<f64>,
    /// Rated overpressure less the overpressure, Pa (null for zero-pressure; negative: burst risk).
    pub superpressure_margin_pa: Option<f64>,
    /// The overpressure exceeds the rating.
    pub over_rating: bool,
    /// Gas temperature, K.
    pub gas_temperature_k: Option<f64>,
    /// Air temperature, K.
    pub air_temperature_k: Option<f64>,
}

impl BalloonGasState {
    /// The JSON view of `gas`.
    pub fn new(gas: &crate::mission::replay::BalloonGas) -> Self {
        let s = gas.state;
        Self {
            gas: gas.model.name().into(),
            altitude_m: gas.altitude_m,
            helium_kg: gas.helium_kg,
            leaked_kg: gas.leaked_kg,
            vented_kg: gas.vented_kg,
            vented_now_kg: gas.vented_now_kg,
            fill_fraction: s.map(|s| s.fill_fraction),
            superpressure_pa: s.map(|s| s.superpressure_pa),
            superpressure_margin_pa: s.and_then(|s| s.superpressure_margin_pa),
            over_rating: s.is_some_and(|s| s.is_over_rating()),
            gas_temperature_k: s.map(|s| s.gas_temperature_k),
            air_temperature_k: s.map(|s| s.air_temperature_k),
        }
    }
}

impl MissionState {
    /// The state of `record`.
    pub fn new(record: &InstantRecord) -> Self {
        let s = record.solution();
        let f = record.failure();
        let middle = s.and_then(|s| s.middle);
        Self {
            time: utc_rfc3339(record.time),
            index: record.index as u64,
            status: if s.is_some() { "ok" } else { "failed" }.into(),
            failure_reason: f.map(|f| f.reason.code().to_string()),
            failure_message: f.map(|f| f.to_string()),
            failure_altitude_m: f.map(|f| f.altitude_m),
            elapsed_days: record.elapsed_days,
            tether_length_m: s.map(|s| s.tether_length_m),
            payout_m: record.payout_m,
            payout_rate_m_per_h: record.payout_rate_m_per_h,
            max_tension_n: s.map(|s| s.max_tension_n),
            max_tension_kgf: s.map(|s| s.max_tension_n / G),
            max_tension_altitude_m: s.map(|s| s.max_tension_altitude_m),
            max_tension_arc_length_m: s.map(|s| s.max_tension_arc_length_m),
            ksf: s.map(|s| s.safety_factor()),
            theta_ground_deg: s.map(|s| s.ground_angle_deg()),
            ground_tension_east_n: s.map(|s| s.ground_tension_n.x),
            ground_tension_north_n: s.map(|s| s.ground_tension_n.y),
            ground_tension_up_n: s.map(|s| s.ground_tension_n.z),
            middle_altitude_m: middle.map(|m| m.altitude_m),
            top_offset_east_m: s.map(|s| s.top_offset_m.x),
            top_offset_north_m: s.map(|s| s.top_offset_m.y),
            middle_offset_east_m: middle.map(|m| m.offset_m.x),
            middle_offset_north_m: middle.map(|m| m.offset_m.y),
            top_helium_kg: record.top_helium_kg,
            middle_helium_kg: record.middle_helium_kg,
            top_net_lift_n: record.top_net_lift_n,
            middle_net_lift_n: middle.map(|m| m.load.net_lift_n),
            sun_elevation_deg: record.sun_elevation_deg,
            top_balloon: BalloonGasState::new(&record.top_gas),
            middle_balloon: record.middle_gas.as_ref().map(BalloonGasState::new),
        }
    }
}

/// `/mission/state` in the MCAP log: the instant's [`MissionState`] and, for the viewer's plots,
/// the winch speed and the operator's thresholds (constants of the run, so that a plot can draw
/// them as reference lines beside the value).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct MissionStateMessage {
    /// The instant's scalars.
    #[serde(flatten)]
    pub state: MissionState,
    /// Winch speed |pay-out rate| since the previous instant, m/h.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub winch_speed_m_per_h: Option<f64>,
    /// K_SF the system was designed for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ksf_design: Option<f64>,
    /// K_SF under this is an event.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ksf_warning: Option<f64>,
    /// θ(h_gnd) under this is an event, degrees.
    pub theta_warning_deg: f64,
    /// A winch speed above this is an event, m/h.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_winch_rate_m_per_h: Option<f64>,
}

impl MissionStateMessage {
    /// The message of `record` with the run's `design_ksf` and event `thresholds`.
    pub fn new(record: &InstantRecord, design_ksf: Option<f64>, thresholds: &EventThresholds) -> Self {
        Self {
            state: MissionState::new(record),
            winch_speed_m_per_h: record.payout_rate_m_per_h.map(f64::abs),
            ksf_design: design_ksf,
            ksf_warning: thresholds.ksf_warning,
            theta_warning_deg: thresholds.theta_warning_deg,
            max_winch_rate_m_per_h: thresholds.max_winch_rate_m_per_h,
        }
    }
}

/// The tether profile of one instant as arrays (`/tether/profile`), for X-Y plots.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct TetherProfileMessage {
    /// Valid time, RFC 3339 UTC.
    pub time: String,
    /// Arc length below the top balloon, m.
    pub arc_length_m: Vec<f64>,
    /// Altitude, m.
    pub altitude_m: Vec<f64>,
    /// East of the winch, m.
    pub east_m: Vec<f64>,
    /// North of the winch, m.
    pub north_m: Vec<f64>,
    /// Tension magnitude, N.
    pub tension_n: Vec<f64>,
    /// Tension magnitude, kgf.
    pub tension_kgf: Vec<f64>,
}

impl TetherProfileMessage {
    /// The profile of `record` (empty arrays if it failed).
    pub fn new(record: &InstantRecord) -> Self {
        let nodes = record.solution().map_or(&[][..], |s| &s.nodes[..]);
        let column =
            |f: &dyn Fn(&crate::physics::equilibrium::TetherNode) -> f64| nodes.iter().map(f).collect::<Vec<f64>>();
        Self {
            time: utc_rfc3339(record.time),
            arc_length_m: column(&|n| n.arc_length_m),
            altitude_m: column(&|n| n.position_enu_m.z),
            east_m: column(&|n| n.position_enu_m.x),
            north_m: column(&|n| n.position_enu_m.y),
            tension_n: column(&|n| n.tension_n.norm()),
            tension_kgf: column(&|n| n.tension_n.norm() / G),
        }
    }
}

/// The wind profile of one instant (`/wind/profile`).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct WindProfileMessage {
    /// Valid time, RFC 3339 UTC.
    pub time: String,
    /// Altitude, m.
    pub altitude_m: Vec<f64>,
    /// Toward east, m/s.
    pub u_m_s: Vec<f64>,
    /// Toward north, m/s.
    pub v_m_s: Vec<f64>,
    /// Speed, m/s.
    pub speed_m_s: Vec<f64>,
    /// Meteorological direction (FROM), degrees.
    pub direction_deg: Vec<f64>,
    /// Air temperature, K, if the profile has it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub temperature_k: Option<Vec<f64>>,
    /// Air pressure, Pa, if the profile has it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pressure_pa: Option<Vec<f64>>,
}

impl WindProfileMessage {
    /// The message for `profile` at `record`'s time.
    pub fn new(record: &InstantRecord, profile: &WindProfile) -> Self {
        let (u, v) = (profile.u_m_s(), profile.v_m_s());
        Self {
            time: utc_rfc3339(record.time),
            altitude_m: profile.altitudes_m().to_vec(),
            u_m_s: u.to_vec(),
            v_m_s: v.to_vec(),
            speed_m_s: profile.speeds_m_s(),
            direction_deg: u.iter().zip(v).map(|(u, v)| wind_direction_deg(*u, *v)).collect(),
            temperature_k: profile.thermo().map(|t| t.temperature_k.clone()),
            pressure_pa: profile.thermo().map(|t| t.pressure_pa.clone()),
        }
    }
}

impl BalloonGasState {
    fn write_members(&self, o: &mut JsonObject<'_>) {
        o.string("gas", &self.gas);
        o.opt_number("altitude_m", self.altitude_m);
        o.number("helium_kg", self.helium_kg);
        o.number("leaked_kg", self.leaked_kg);
        o.number("vented_kg", self.vented_kg);
        o.number("vented_now_kg", self.vented_now_kg);
        o.opt_number("fill_fraction", self.fill_fraction);
        o.opt_number("superpressure_pa", self.superpressure_pa);
        o.opt_number("superpressure_margin_pa", self.superpressure_margin_pa);
        o.boolean("over_rating", self.over_rating);
        o.opt_number("gas_temperature_k", self.gas_temperature_k);
        o.opt_number("air_temperature_k", self.air_temperature_k);
    }
}

impl MissionState {
    fn write_members(&self, o: &mut JsonObject<'_>) {
        o.string("time", &self.time);
        o.integer("index", self.index);
        o.string("status", &self.status);
        o.opt_string("failure_reason", self.failure_reason.as_deref());
        o.opt_string("failure_message", self.failure_message.as_deref());
        o.opt_number("failure_altitude_m", self.failure_altitude_m);
        o.number("elapsed_days", self.elapsed_days);
        o.opt_number("tether_length_m", self.tether_length_m);
        o.opt_number("payout_m", self.payout_m);
        o.opt_number("payout_rate_m_per_h", self.payout_rate_m_per_h);
        o.opt_number("max_tension_n", self.max_tension_n);
        o.opt_number("max_tension_kgf", self.max_tension_kgf);
        o.opt_number("max_tension_altitude_m", self.max_tension_altitude_m);
        o.opt_number("max_tension_arc_length_m", self.max_tension_arc_length_m);
        o.opt_number("ksf", self.ksf);
        o.opt_number("theta_ground_deg", self.theta_ground_deg);
        o.opt_number("ground_tension_east_n", self.ground_tension_east_n);
        o.opt_number("ground_tension_north_n", self.ground_tension_north_n);
        o.opt_number("ground_tension_up_n", self.ground_tension_up_n);
        o.opt_number("middle_altitude_m", self.middle_altitude_m);
        o.opt_number("top_offset_east_m", self.top_offset_east_m);
        o.opt_number("top_offset_north_m", self.top_offset_north_m);
        o.opt_number("middle_offset_east_m", self.middle_offset_east_m);
        o.opt_number("middle_offset_north_m", self.middle_offset_north_m);
        o.number("top_helium_kg", self.top_helium_kg);
        o.opt_number("middle_helium_kg", self.middle_helium_kg);
        o.number("top_net_lift_n", self.top_net_lift_n);
        o.opt_number("middle_net_lift_n", self.middle_net_lift_n);
        o.opt_number("sun_elevation_deg", self.sun_elevation_deg);
        let mut top = o.object("top_balloon");
        self.top_balloon.write_members(&mut top);
        top.end();
        if let Some(middle) = &self.middle_balloon {
            let mut m = o.object("middle_balloon");
            middle.write_members(&mut m);
            m.end();
        }
    }
}

impl MissionStateMessage {
    /// Appends the message's JSON to `out`: the bytes of [`super::json::to_json`] of
    /// it, without the `serde_json::Value` in between (checked against it in the tests).
    pub fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = JsonObject::new(out);
        self.state.write_members(&mut o);
        o.opt_number("winch_speed_m_per_h", self.winch_speed_m_per_h);
        o.opt_number("ksf_design", self.ksf_design);
        o.opt_number("ksf_warning", self.ksf_warning);
        o.number("theta_warning_deg", self.theta_warning_deg);
        o.opt_number("max_winch_rate_m_per_h", self.max_winch_rate_m_per_h);
        o.end();
    }
}

impl TetherProfileMessage {
    /// Appends the message's JSON to `out`: the bytes of [`super::json::to_json`] of it.
    pub fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = JsonObject::new(out);
        o.string("time", &self.time);
        o.numbers("arc_length_m", &self.arc_length_m);
        o.numbers("altitude_m", &self.altitude_m);
        o.numbers("east_m", &self.east_m);
        o.numbers("north_m", &self.north_m);
        o.numbers("tension_n", &self.tension_n);
        o.numbers("tension_kgf", &self.tension_kgf);
        o.end();
    }
}

impl WindProfileMessage {
    /// Appends the message's JSON to `out`: the bytes of [`super::json::to_json`] of it.
    pub fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = JsonObject::new(out);
        o.string("time", &self.time);
        o.numbers("altitude_m", &self.altitude_m);
        o.numbers("u_m_s", &self.u_m_s);
        o.numbers("v_m_s", &self.v_m_s);
        o.numbers("speed_m_s", &self.speed_m_s);
        o.numbers("direction_deg", &self.direction_deg);
        if let Some(t) = &self.temperature_k {
            o.numbers("temperature_k", t);
        }
        if let Some(p) = &self.pressure_pa {
            o.numbers("pressure_pa", p);
        }
        o.end();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::json::to_json;

    fn written(write: impl Fn(&mut Vec<u8>)) -> String {
        let mut out = b"prefix ".to_vec();
        write(&mut out);
        String::from_utf8(out).unwrap().strip_prefix("prefix ").unwrap().to_string()
    }

    fn gas(altitude_m: Option<f64>, superpressure_pa: Option<f64>) -> BalloonGasState {
        BalloonGasState {
            gas: "superpressure".into(),
            altitude_m,
            helium_kg: 123.456_789_012_345,
            leaked_kg: 0.0,
            vented_kg: 1e-300,
            vented_now_kg: -0.0,
            fill_fraction: Some(f64::NAN),
            superpressure_pa,
            superpressure_margin_pa: Some(f64::INFINITY),
            over_rating: true,
            gas_temperature_k: Some(216.65),
            air_temperature_k: None,
        }
    }

    #[test]
    fn written_json_is_byte_for_byte_the_serde_path_with_nulls_left_out() {
        let state = MissionState {
            time: "2019-07-01T00:00:00Z".into(),
            index: 18_446_744_073_709_551_615,
            status: "failed".into(),
            failure_reason: Some("tether_horizontal".into()),
            failure_message: Some("a \"quoted\" \\ message\nwith θ, a tab\t and \u{1}".into()),
            failure_altitude_m: Some(12_345.678_9),
            elapsed_days: 1.0 / 3.0,
            tether_length_m: None,
            payout_m: Some(f64::NAN),
            payout_rate_m_per_h: Some(-1.5e21),
            max_tension_n: Some(1e-7),
            max_tension_kgf: Some(f64::NEG_INFINITY),
            max_tension_altitude_m: Some(0.1 + 0.2),
            max_tension_arc_length_m: Some(3.0),
            ksf: Some(2.999_999_999_999_999_6),
            theta_ground_deg: Some(-0.0),
            ground_tension_east_n: Some(f64::MAX),
            ground_tension_north_n: Some(f64::MIN_POSITIVE),
            ground_tension_up_n: Some(5e-324),
            middle_altitude_m: None,
            top_offset_east_m: Some(1e16),
            top_offset_north_m: Some(123_456_789.0),
            middle_offset_east_m: None,
            middle_offset_north_m: None,
            top_helium_kg: f64::NAN,
            middle_helium_kg: Some(42.0),
            top_net_lift_n: 9.806_65,
            middle_net_lift_n: None,
            sun_elevation_deg: Some(-12.5),
            top_balloon: gas(Some(20_000.0), Some(250.0)),
            middle_balloon: None,
        };
        let with_middle = MissionState { middle_balloon: Some(gas(None, None)), ..state.clone() };
        for state in [state, with_middle] {
            for (ksf_design, theta) in [(Some(3.1), 30.0), (None, f64::NAN)] {
                let message = MissionStateMessage {
                    state: state.clone(),
                    winch_speed_m_per_h: Some(600.25),
                    ksf_design,
                    ksf_warning: None,
                    theta_warning_deg: theta,
                    max_winch_rate_m_per_h: Some(1e3),
                };
                let expected = String::from_utf8(to_json(&message).unwrap()).unwrap();
                assert_eq!(written(|out| message.write_json(out)), expected);
            }
        }
        let numbers = vec![0.0, -0.0, f64::NAN, 1.0 / 3.0, 1e300, f64::INFINITY, 2.5e-8];
        let profile = TetherProfileMessage {
            time: "t".into(),
            arc_length_m: numbers.clone(),
            altitude_m: vec![],
            east_m: vec![1.0],
            north_m: numbers.clone(),
            tension_n: vec![f64::NAN],
            tension_kgf: numbers.clone(),
        };
        assert_eq!(written(|out| profile.write_json(out)), String::from_utf8(to_json(&profile).unwrap()).unwrap());
        let mut wind = WindProfileMessage {
            time: "2019-07-01T06:00:00.5Z".into(),
            altitude_m: numbers.clone(),
            u_m_s: vec![],
            v_m_s: vec![7.0],
            speed_m_s: numbers.clone(),
            direction_deg: vec![359.999_999_999_9],
            temperature_k: None,
            pressure_pa: None,
        };
        assert_eq!(written(|out| wind.write_json(out)), String::from_utf8(to_json(&wind).unwrap()).unwrap());
        wind.temperature_k = Some(numbers.clone());
        wind.pressure_pa = Some(vec![101_325.0]);
        assert_eq!(written(|out| wind.write_json(out)), String::from_utf8(to_json(&wind).unwrap()).unwrap());
    }
}
