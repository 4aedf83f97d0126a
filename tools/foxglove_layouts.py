#!/usr/bin/env python3
"""Builds the eight Foxglove layouts from one panel list each, so that both formats show the same thing.

  tools/foxglove-layout.json                   replay, classic format (Lichtblick, Foxglove Studio 1.x)
  tools/foxglove-launch-layout.json            launch, classic format
  tools/foxglove-ensemble-layout.json          replay --members all, classic format
  tools/foxglove-simulate-layout.json          simulate --mcap, classic format
  tools/foxglove-*layout.current.json          the same four in current Foxglove (layout schema 0.62)

The current-format files are built with the official `foxglove-sdk` package's `foxglove.layouts`
types (so that format is what the SDK accepts); the classic files are plain JSON, checked in the
real Lichtblick app (docs/guide/foxglove.md). The outputs are committed: CI never runs this script
(tests/it/layouts.rs checks the committed files against real logs). Regenerate, or check that the
committed files are up to date:

  python3 -m venv /tmp/fg-venv && /tmp/fg-venv/bin/pip install foxglove-sdk==0.30.3
  /tmp/fg-venv/bin/python tools/foxglove_layouts.py          # writes the eight files
  /tmp/fg-venv/bin/python tools/foxglove_layouts.py --check  # exit 1 if any differs

What the real viewer needs, and why the layouts look as they do:
- Titles: Lichtblick reads `lichtblickPanelTitle` (since v1.15), Foxglove Studio 1.x
  `foxglovePanelTitle`: the classic files carry both; the current format has its own `title`.
- Time plots: a 1-2-plot tab each (tension and K_SF; angle and length; winch; gas), legends on
  top of the plot (not over the data) without values, since the viewer prints them unrounded
  (16 digits). The X axis is the day of the mission: Lichtblick's time axis counts seconds from the
  start, so its plots take `elapsed_days` as a custom X path (`xAxisVal: custom`); the current
  format keeps the time axis with dates (`xAxisDisplayMethod: absolute`). A custom X pairs the
  X and Y values by their index, so every series of a plot reads the messages through the same
  filter as its X (`/mission/state{status=="ok"}`: a failed instant has no tension), and a series
  that is present in every message it passes. A numeric filter compares with a quoted number
  (`{held>="1"}`): Lichtblick parses an unquoted integer as a BigInt, which its custom-X plot
  cannot serialise (the panel fails with "Do not know how to serialize a BigInt"), and compares a
  number with a string as numbers.
- Events: the Log panel shows only what was played through (after a seek, the latest event), so
  a Table panel beside it shows `/events/list.events`, every event up to the current time.
- 3D: `frame:world` and (launch) `frame:ascent_view` hidden, so that no frame axis or frame-to-frame
  link is drawn across the scene; transforms preloaded, so that the `site` frame is known from the
  first message and after every seek; a black background, on which the labels' own black boxes
  do not show; the launch has a second view framed on the lowest 5 km, where an ascent starts.
"""

import json
import sys
from pathlib import Path

import foxglove.layouts as fl

TOOLS = Path(__file__).resolve().parent

# The 3D camera over the site frame (ENU at the winch, z up). From the south (thetaOffset 0),
# 10° above the horizon, vertical field of view 45°. Replay: fixed on the centre of the bundled
# T1 month's bounding box (east −5.9…12.6 km, north −1.7…2.2 km, up 0…28.6 km); tests/it/layouts.rs
# projects every node and balloon of every instant into the panel and requires them inside.
REPLAY_CAMERA = dict(distance=42000.0, phi=80.0, theta_offset=0.0, target_offset=(3300.0, 200.0, 14300.0))
# Simulate: the same system about one instant; framed for T1's 30 km.
SIMULATE_CAMERA = dict(distance=42000.0, phi=80.0, theta_offset=0.0, target_offset=(2000.0, 0.0, 14300.0))
# Launch, whole ascent: follows the `ascent_view` frame (middle of winch → top balloon), framed for
# the full height and for the drift of the day tests/it/layouts.rs projects (2019-07-10: a step
# with the tether 20 km downwind at 11.5 km).
LAUNCH_CAMERA = dict(distance=46000.0, phi=80.0, theta_offset=0.0, target_offset=(0.0, 0.0, 0.0))
# Launch, the lowest 5 km above the winch: fixed, where the first steps of every ascent are.
LAUNCH_LOW_CAMERA = dict(distance=7000.0, phi=80.0, theta_offset=0.0, target_offset=(0.0, 0.0, 2600.0))
FOVY_DEG = 45.0


# The series colours, named in the plot titles (the legends are hidden: see the notes above).
COLOURS = {"blue": "#4e98e2", "grey": "#9aa5b1", "orange": "#e8a33d", "green": "#5cc96b", "yellow": "#ffd84d"}


def series(value, label, colour="blue", dashed=False, width=None):
    return dict(value=value, label=label, color=COLOURS[colour], colour=colour, dashed=dashed, width=width)


def named(title, lines):
    """The title with each series and its colour when there are several: the plot's legend."""
    if len(lines) < 2:
        return title
    return title + ": " + ", ".join(f"{l['label']} {l['colour']}{' thin' if l['dashed'] else ''}" for l in lines)


def days_plot(title, topic, filter_, lines):
    """Y paths of `topic` against its `elapsed_days`, every path through the same `filter_`."""
    prefix = f"{topic}{filter_}"
    return dict(kind="days_plot", title=named(title, lines), x=f"{prefix}.elapsed_days",
                lines=[dict(l, value=f"{prefix}.{l['value']}") for l in lines])


def time_plot(title, lines):
    return dict(kind="time_plot", title=named(title, lines), lines=lines)


def xy_plot(title, x, lines):
    return dict(kind="xy_plot", title=named(title, lines), x=x, lines=lines)


def tabs(active, items):
    """[(tab title, tree)]: a tab panel, the first tab shown."""
    return dict(kind="tabs", active=active, items=items)


REF, WARN, SECOND = "grey", "orange", "green"
S = "/mission/state"
OK = '{status=="ok"}'
P = "/tether/profile"


def profile_plots():
    return {
        "profile_east": xy_plot("altitude vs east (m)", f"{P}.east_m[:]",
                                [series(f"{P}.altitude_m[:]", "altitude (m)")]),
        "profile_north": xy_plot("altitude vs north (m)", f"{P}.north_m[:]",
                                 [series(f"{P}.altitude_m[:]", "altitude (m)")]),
        "profile_tension": xy_plot("altitude (m) vs tension (kgf)", f"{P}.tension_kgf[:]",
                                   [series(f"{P}.altitude_m[:]", "altitude (m)")]),
    }


def with_scene_and_events(title, camera, panels, plots):
    """The 3D scene beside the `plots` (a tree), and below both the events: every event so far
    (a Table panel, whole at any seek) beside the Log panel (what playback went through)."""
    panels.update({
        "scene": dict(kind="3d", title=title, topics=["/tether/scene"], follow_tf="site", follow_mode="follow-none",
                      camera=camera),
        "events_list": dict(kind="table", title="events so far (all, up to this time)", topic="/events/list.events"),
        "events": dict(kind="log", title="events as played", topic="/events"),
    })
    return ("column", [(68, ("row", [(52, "scene"), (48, plots)])), (32, ("row", [(72, "events_list"), (28, "events")]))])


REPLAY_PANELS = {
    "tension": days_plot("max tension (kgf) by mission day", S, OK, [series("max_tension_kgf", "max tension (kgf)")]),
    "ksf": days_plot("K_SF by mission day", S, OK, [
        series("ksf", "K_SF"),
        series("ksf_design", "design", REF, True),
        series("ksf_warning", "warning", WARN, True),
    ]),
    "theta": days_plot("θ(h_gnd) (°) by mission day", S, OK, [
        series("theta_ground_deg", "θ(h_gnd)"),
        series("theta_warning_deg", "warning", WARN, True),
    ]),
    "length": days_plot("tether length (m) by mission day", S, OK, [series("tether_length_m", "tether paid out (m)")]),
    "middle": days_plot("middle balloon altitude (m) by mission day", S, OK,
                        [series("middle_altitude_m", "middle altitude (m)")]),
    # The rate needs a held instant before: the series pass instants that have one.
    "winch": days_plot("winch (m/h) by mission day", S, '{winch_speed_m_per_h>="0"}', [
        series("payout_rate_m_per_h", "pay-out rate (< 0 reeling in)"),
        series("winch_speed_m_per_h", "speed", SECOND),
        series("max_winch_rate_m_per_h", "limit", WARN, True),
    ]),
    # One plot a balloon: the month's leak (T1's top: 1,136.3 → 1,122.2 kg) is a slope only on its own scale.
    "helium_top": days_plot("top balloon helium held (kg): filled − leaked − vented", S, OK,
                            [series("top_balloon.helium_kg", "top balloon")]),
    "helium_middle": days_plot("middle balloon helium held (kg)", S, OK,
                               [series("middle_balloon.helium_kg", "middle balloon", SECOND)]),
    "superpressure": days_plot("gas overpressure (Pa; 0 when slack or zero-pressure)", S, OK, [
        series("top_balloon.superpressure_pa", "top balloon"),
        series("middle_balloon.superpressure_pa", "middle balloon", SECOND),
    ]),
    **profile_plots(),
    "state": dict(kind="raw", title="mission state now", topic=S),
}
REPLAY_TREE = with_scene_and_events("tether and balloons (colour: tension / allowable)", REPLAY_CAMERA, REPLAY_PANELS,
                                    tabs(0, [
                                        ("tension, K_SF", ("column", [(1, "tension"), (1, "ksf")])),
                                        ("angle, length", ("column", [(1, "theta"), (1, "length"), (1, "middle")])),
                                        ("winch", "winch"),
                                        ("gas", ("column", [(1, "helium_top"), (1, "helium_middle"), (1, "superpressure")])),
                                        ("tether now", ("row", [(1, "profile_east"), (1, "profile_north"),
                                                                (1, "profile_tension")])),
                                        ("state", "state"),
                                    ]))

SIMULATE_PANELS = {
    "tension": time_plot("max tension (kgf) by simulation second", [series(f"{S}.max_tension_kgf", "max tension (kgf)")]),
    "ksf": time_plot("K_SF by simulation second", [
        series(f"{S}.ksf", "K_SF"),
        series(f"{S}.ksf_design", "design", REF, True),
        series(f"{S}.ksf_warning", "warning", WARN, True),
    ]),
    "theta": time_plot("θ(h_gnd) (°) by simulation second", [
        series(f"{S}.theta_ground_deg", "θ(h_gnd)"),
        series(f"{S}.theta_warning_deg", "warning", WARN, True),
    ]),
    "altitude": time_plot("top balloon altitude (m) by simulation second", [series(f"{S}.top_altitude_m", "top (m)")]),
    "length": time_plot("tether length (m) by simulation second", [
        series(f"{S}.tether_length_m", "paid out"),
        series(f"{S}.stretched_length_m", "stretched", SECOND),
    ]),
    "winch": time_plot("winch (m/h) by simulation second", [
        series(f"{S}.payout_rate_m_per_h", "pay-out rate (< 0 reeling in)"),
        series(f"{S}.max_winch_rate_m_per_h", "limit", WARN, True),
    ]),
    "speed": time_plot("fastest node (m/s) by simulation second", [series(f"{S}.max_node_speed_m_s", "speed (m/s)")]),
    "superpressure": time_plot("gas overpressure (Pa) by simulation second", [
        series(f"{S}.top_balloon.superpressure_pa", "top balloon"),
        series(f"{S}.middle_balloon.superpressure_pa", "middle balloon", SECOND),
    ]),
    **profile_plots(),
    "state": dict(kind="raw", title="motion state now", topic=S),
}
SIMULATE_TREE = with_scene_and_events("tether and balloons (colour: tension / allowable)", SIMULATE_CAMERA,
                                      SIMULATE_PANELS, tabs(0, [
                                          ("tension, K_SF", ("column", [(1, "tension"), (1, "ksf")])),
                                          ("angle, height", ("column", [(1, "theta"), (1, "altitude"), (1, "length")])),
                                          ("winch, speed", ("column", [(1, "winch"), (1, "speed")])),
                                          ("gas", "superpressure"),
                                          ("tether now", ("row", [(1, "profile_east"), (1, "profile_north"),
                                                                  (1, "profile_tension")])),
                                          ("state", "state"),
                                      ]))

L = "/launch"
A = f"{L}/ascent"
LAUNCH_PANELS = {
    "scene": dict(kind="3d", title="whole ascent (camera follows the rising system)", topics=[f"{L}/scene"],
                  follow_tf="ascent_view", follow_mode="follow-position", camera=LAUNCH_CAMERA),
    "scene_low": dict(kind="3d", title="lowest 5 km: the winch and the first steps", topics=[f"{L}/scene"],
                      follow_tf="site", follow_mode="follow-none", camera=LAUNCH_LOW_CAMERA),
    "ascent": xy_plot("this ascent: max tension (kgf) vs top-balloon altitude (m)", f"{A}.top_altitude_m[:]", [
        series(f"{A}.max_tension_kgf[:]", "whole ascent", REF),
        series(f"{L}/progress.max_tension_so_far_kgf[:]", "up to this step", "yellow", width=3),
        series(f"{A}.allowable_tension_kgf[:]", "allowable", WARN, True),
    ]),
    "screen": days_plot("every launch: peak tension (kgf) by day of the series", A, '{peak_tension_kgf>="0"}', [
        series("peak_tension_kgf", "peak tension"),
        series("allowable_kgf", "allowable", WARN, True),
    ]),
    "state": dict(kind="raw", title="this step", topic=f"{L}/state"),
}
LAUNCH_TREE = ("row", [
    (42, "scene"),
    (20, "scene_low"),
    (38, ("column", [(45, "ascent"), (30, "screen"), (25, "state")])),
])

E = "/ensemble/spread"
HELD = '{held>="1"}'


def band(quantity):
    """min and max as thin grey lines about the median: the members' band at every instant."""
    return [
        series(f"{quantity}.median", "median"),
        series(f"{quantity}.min", "min", REF, True),
        series(f"{quantity}.max", "max", REF, True),
    ]


ENSEMBLE_PANELS = {
    "tension": days_plot("max tension (kgf) over the members, by day", E, HELD, band("max_tension_kgf")),
    "ksf": days_plot("K_SF over the members, by day", E, HELD, band("ksf")),
    "theta": days_plot("θ(h_gnd) (°) over the members, by day", E, HELD, band("theta_ground_deg")),
    "middle": days_plot("middle balloon altitude (m) over the members, by day", E, HELD, band("middle_altitude_m")),
    "held": days_plot("members holding the target altitude, by day", E, '{members>="1"}',
                      [series("held", "held"), series("members", "members", REF, True)]),
    "state": dict(kind="raw", title="spread now", topic=E),
}
ENSEMBLE_TREE = ("row", [
    (66, ("column", [(1, ("row", [(1, "tension"), (1, "ksf")])), (1, ("row", [(1, "theta"), (1, "middle")]))])),
    (34, ("column", [(1, "held"), (1, "state")])),
])


# ---------------------------------------------------------------- classic (Lichtblick) format
def titled(title, cfg):
    """Both title keys: Lichtblick's (since v1.15) and Foxglove Studio 1.x's."""
    return {"lichtblickPanelTitle": title, "foxglovePanelTitle": title, **cfg}


def classic_paths(p):
    paths = []
    for s in p["lines"]:
        path = {"value": s["value"], "enabled": True, "timestampMethod": "receiveTime", "label": s["label"]}
        if s["color"]:
            path["color"] = s["color"]
        if s["dashed"]:
            path["lineSize"] = 1
        if s["width"]:
            path["lineSize"] = s["width"]
        paths.append(path)
    return paths


def classic_config(p):
    if p["kind"] in ("days_plot", "time_plot", "xy_plot"):
        axis = {"days_plot": "custom", "time_plot": "timestamp", "xy_plot": "currentCustom"}[p["kind"]]
        cfg = {
            "paths": classic_paths(p),
            "showXAxisLabels": True,
            "showYAxisLabels": True,
            "showLegend": False,
            "legendDisplay": "top",
            "showPlotValuesInLegend": False,
            "isSynced": p["kind"] == "time_plot",
            "xAxisVal": axis,
            "sidebarDimension": 240,
        }
        if p["kind"] != "time_plot":
            cfg["xAxisPath"] = {"value": p["x"], "enabled": True}
        return "Plot", titled(p["title"], cfg)
    if p["kind"] == "3d":
        c = p["camera"]
        return "3D", titled(p["title"], {
            "cameraState": {
                "distance": c["distance"], "perspective": True, "phi": c["phi"], "thetaOffset": c["theta_offset"],
                "targetOffset": list(c["target_offset"]), "target": [0, 0, 0], "targetOrientation": [0, 0, 0, 1],
                "fovy": FOVY_DEG, "near": 10, "far": 1000000,
            },
            "followMode": p["follow_mode"],
            "followTf": p["follow_tf"],
            "scene": {"enableStats": False, "backgroundColor": "#000000",
                      "transforms": {"axisScale": 2000, "labelSize": 0, "showLabel": False, "enablePreloading": True}},
            "transforms": {"frame:world": {"visible": False}, "frame:site": {"visible": True},
                           "frame:ascent_view": {"visible": False}},
            "topics": {t: {"visible": True} for t in p["topics"]},
            "layers": {
                "grid-1km": {
                    "visible": True, "frameLocked": True, "label": "1 km grid on the ground", "instanceId": "grid-1km",
                    "layerId": "foxglove.Grid", "frameId": "site", "size": 40000, "divisions": 40, "lineWidth": 1,
                    "color": "#3a5068", "position": [0, 0, 0], "rotation": [0, 0, 0], "order": 1,
                }
            },
        })
    if p["kind"] == "log":
        return "RosOut", titled(p["title"], {"searchTerms": [], "minLogLevel": 1, "topicToRender": p["topic"]})
    if p["kind"] == "table":
        return "Table", titled(p["title"], {"topicPath": p["topic"]})
    if p["kind"] == "raw":
        return "RawMessages", titled(p["title"], {"topicPath": p["topic"], "diffEnabled": False, "diffMethod": "custom",
                                                  "diffTopicPath": "", "showFullMessageForDiff": False})
    raise ValueError(p["kind"])


def classic_tree(node, ids, config):
    if isinstance(node, str):
        return ids[node]
    if isinstance(node, dict) and node["kind"] == "tabs":
        tab_id = "Tab!plots"
        config[tab_id] = titled("plots", {
            "activeTabIdx": node["active"],
            "tabs": [{"title": title, "layout": classic_tree(tree, ids, config)} for title, tree in node["items"]],
        })
        return tab_id
    direction, items = node
    if len(items) == 1:
        return classic_tree(items[0][1], ids, config)
    (w, first), rest = items[0], items[1:]
    total = sum(x[0] for x in items)
    return {
        "direction": direction,
        "first": classic_tree(first, ids, config),
        "second": classic_tree((direction, rest), ids, config),
        "splitPercentage": round(100 * w / total, 2),
    }


def classic(panels, tree):
    config, ids = {}, {}
    for key, p in panels.items():
        kind, cfg = classic_config(p)
        ids[key] = f"{kind}!{key}"
        config[ids[key]] = cfg
    layout = classic_tree(tree, ids, config)
    return {"configById": config, "globalVariables": {}, "userNodes": {}, "playbackConfig": {"speed": 1},
            "layout": layout}


# ---------------------------------------------------------------- current Foxglove (SDK types)
def current_panel(p):
    if p["kind"] in ("days_plot", "time_plot", "xy_plot"):
        xy = p["kind"] == "xy_plot"
        paths = [
            fl.PlotSeries(value=s["value"], label=s["label"], enabled=True, color=s["color"],
                          line_style="dashed" if s["dashed"] else None, line_size=s["width"],
                          timestamp_method=None if xy else "receiveTime")
            for s in p["lines"]
        ]
        if xy:
            cfg = fl.PlotConfig(paths=paths, x_axis_val="currentCustom", x_axis_path=fl.PlotXAxisPath(value=p["x"], enabled=True),
                                show_legend=False, legend_display="top", show_plot_values_in_legend=False)
        else:
            # The current format's time axis shows dates (days of a replay) or elapsed seconds.
            method = "absolute" if p["kind"] == "days_plot" else "relative"
            cfg = fl.PlotConfig(paths=paths, x_axis_val="timestamp", x_axis_display_method=method, is_synced=True,
                                show_legend=False, legend_display="top", show_plot_values_in_legend=False)
        return fl.PlotPanel(title=p["title"], config=cfg)
    if p["kind"] == "3d":
        c = p["camera"]
        return fl.ThreeDeePanel(
            title=p["title"],
            config=fl.ThreeDeeConfig(
                camera_state=fl.ThreeDeeCameraState(
                    distance=c["distance"], perspective=True, phi=c["phi"], theta_offset=c["theta_offset"],
                    target_offset=tuple(c["target_offset"]), target=(0.0, 0.0, 0.0), target_orientation=(0.0, 0.0, 0.0, 1.0),
                    fovy=FOVY_DEG, near=10.0, far=1000000.0,
                ),
                follow_tf=p["follow_tf"],
                follow_mode=p["follow_mode"],
                scene=fl.BaseRendererSceneSettings(background_color="#000000", enable_stats=False,
                                                   transforms=fl.BaseRendererTransforms(enable_preloading=True)),
                transforms={f"frame:{f}": fl.BaseRendererLayerSettingsTransform(visible=False)
                            for f in ("world", "ascent_view")},
                topics={t: fl.BaseRendererSceneUpdateTopicSettings(visible=True) for t in p["topics"]},
                layers={"grid-1km": fl.BaseRendererGridLayerSettings(frame_id="site", size=40000, divisions=40,
                                                                      line_width=1, color="#3a5068")},
            ),
        )
    if p["kind"] == "log":
        # The current Log panel can preload the whole topic: every event at any seek.
        return fl.LogPanel(title=p["title"], config=fl.LogConfig(topic_to_render=p["topic"], min_log_level=1, preload=True))
    if p["kind"] == "table":
        return fl.TablePanel(title=p["title"], config=fl.TableConfig(topic_path=p["topic"]))
    if p["kind"] == "raw":
        return fl.RawMessagesPanel(title=p["title"], config=fl.RawMessagesConfig(topic_path=p["topic"]))
    raise ValueError(p["kind"])


def current_tree(node, panels):
    if isinstance(node, str):
        return current_panel(panels[node])
    if isinstance(node, dict) and node["kind"] == "tabs":
        return fl.TabContainer(selected_tab_index=node["active"],
                               tabs=[fl.TabItem(title=t, content=current_tree(n, panels)) for t, n in node["items"]])
    direction, items = node
    return fl.SplitContainer(direction=direction,
                             items=[fl.SplitItem(proportion=w, content=current_tree(n, panels)) for w, n in items])


def current(panels, tree):
    return json.loads(fl.Layout(content=current_tree(tree, panels)).to_json())


def main():
    outputs = {}
    for stem, panels, tree in [
        ("foxglove-layout", REPLAY_PANELS, REPLAY_TREE),
        ("foxglove-launch-layout", LAUNCH_PANELS, LAUNCH_TREE),
        ("foxglove-ensemble-layout", ENSEMBLE_PANELS, ENSEMBLE_TREE),
        ("foxglove-simulate-layout", SIMULATE_PANELS, SIMULATE_TREE),
    ]:
        outputs[f"{stem}.json"] = classic(panels, tree)
        outputs[f"{stem}.current.json"] = current(panels, tree)
    check = "--check" in sys.argv[1:]
    stale = []
    for name, value in outputs.items():
        text = json.dumps(value, indent=2, ensure_ascii=False) + "\n"
        path = TOOLS / name
        if check:
            if not path.exists() or path.read_text() != text:
                stale.append(name)
        else:
            path.write_text(text)
            print(f"wrote {path}")
    if stale:
        print("out of date (run tools/foxglove_layouts.py): " + ", ".join(stale), file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
