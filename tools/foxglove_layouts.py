#!/usr/bin/env python3
"""Builds the six Foxglove layouts from one panel list each, so that both formats show the same thing.

  tools/foxglove-layout.json              replay, classic format (Lichtblick, Foxglove Studio 1.x)
  tools/foxglove-launch-layout.json       launch, classic format
  tools/foxglove-ensemble-layout.json     replay --members all, classic format
  tools/foxglove-layout.current.json      replay, current Foxglove (layout schema 0.62)
  tools/foxglove-launch-layout.current.json  launch, current Foxglove
  tools/foxglove-ensemble-layout.current.json  replay --members all, current Foxglove

The current-format files are built with the official `foxglove-sdk` package's `foxglove.layouts`
types (so that format is what the SDK accepts); the classic files are plain JSON. The outputs are
committed: CI never runs this script (tests/it/layouts.rs checks the committed files against real
logs). Regenerate, or check that the committed files are up to date:

  python3 -m venv /tmp/fg-venv && /tmp/fg-venv/bin/pip install foxglove-sdk==0.30.3
  /tmp/fg-venv/bin/python tools/foxglove_layouts.py          # writes the six files
  /tmp/fg-venv/bin/python tools/foxglove_layouts.py --check  # exit 1 if any differs
"""

import json
import sys
from pathlib import Path

import foxglove.layouts as fl

TOOLS = Path(__file__).resolve().parent

# The 3D camera over the site frame (ENU at the winch, z up). From the south (thetaOffset 0),
# 10° above the horizon, vertical field of view 45°. Replay: fixed on the centre of the bundled
# T1 month's bounding box (east −5.9…12.6 km, north −1.7…2.2 km, up 0…28.6 km); tests/it/layouts.rs
# projects every node and balloon of every instant into a 16:10 panel and requires them inside.
REPLAY_CAMERA = dict(distance=42000.0, phi=80.0, theta_offset=0.0, target_offset=(3300.0, 200.0, 14300.0))
# Launch: follows the `ascent_view` frame (middle of winch → top balloon), framed for the full height.
LAUNCH_CAMERA = dict(distance=42000.0, phi=80.0, theta_offset=0.0, target_offset=(0.0, 0.0, 0.0))
FOVY_DEG = 45.0


def series(value, label, color=None, dashed=False):
    return dict(value=value, label=label, color=color, dashed=dashed)


def time_plot(title, lines, y_label):
    return dict(kind="time_plot", title=title, lines=lines, y_label=y_label)


def xy_plot(title, x, y_lines, x_label, y_label):
    return dict(kind="xy_plot", title=title, x=x, lines=y_lines, x_label=x_label, y_label=y_label)


S = "/mission/state"
P = "/tether/profile"
REF = "#9aa5b1"
REPLAY_PANELS = {
    "tension": time_plot("max tension", [series(f"{S}.max_tension_kgf", "max tension (kgf)")], "kgf"),
    "ksf": time_plot(
        "K_SF",
        [
            series(f"{S}.ksf", "K_SF"),
            series(f"{S}.ksf_design", "design K_SF", REF, True),
            series(f"{S}.ksf_warning", "warning", "#e8a33d", True),
        ],
        "K_SF (-)",
    ),
    "theta": time_plot(
        "θ(h_gnd)",
        [series(f"{S}.theta_ground_deg", "θ(h_gnd) (°)"), series(f"{S}.theta_warning_deg", "warning", "#e8a33d", True)],
        "degrees",
    ),
    "length": time_plot("tether length", [series(f"{S}.tether_length_m", "tether length (m)")], "m"),
    "winch": time_plot(
        "winch pay-out rate",
        [
            series(f"{S}.payout_rate_m_per_h", "pay-out rate (m/h, < 0 reeling in)"),
            series(f"{S}.winch_speed_m_per_h", "winch speed |rate| (m/h)", "#4fb3bf"),
            series(f"{S}.max_winch_rate_m_per_h", "limit", "#e8a33d", True),
        ],
        "m/h",
    ),
    "middle": time_plot("middle balloon altitude", [series(f"{S}.middle_altitude_m", "middle altitude (m)")], "m"),
    "helium": time_plot(
        "helium held (filled − leaked − vented)",
        [series(f"{S}.top_balloon.helium_kg", "top balloon (kg)"),
         series(f"{S}.middle_balloon.helium_kg", "middle balloon (kg)")],
        "kg",
    ),
    "superpressure": time_plot(
        "gas overpressure (superpressure envelopes; 0 when slack or zero-pressure)",
        [series(f"{S}.top_balloon.superpressure_pa", "top balloon (Pa)"),
         series(f"{S}.middle_balloon.superpressure_pa", "middle balloon (Pa)", "#4fb3bf")],
        "Pa",
    ),
    "profile_east": xy_plot(
        "tether now: altitude vs east", f"{P}.east_m[:]", [series(f"{P}.altitude_m[:]", "altitude (m)")], "east (m)", "altitude (m)"
    ),
    "profile_north": xy_plot(
        "tether now: altitude vs north", f"{P}.north_m[:]", [series(f"{P}.altitude_m[:]", "altitude (m)")], "north (m)", "altitude (m)"
    ),
    "profile_tension": xy_plot(
        "tether now: tension vs altitude", f"{P}.tension_kgf[:]", [series(f"{P}.altitude_m[:]", "altitude (m)")], "tension (kgf)", "altitude (m)"
    ),
    "scene": dict(kind="3d", title="tether and balloons (colour: tension / allowable)", topic="/tether/scene",
                  follow_tf="site", follow_mode="follow-none", camera=REPLAY_CAMERA),
    "events": dict(kind="log", title="events", topic="/events"),
    "state": dict(kind="raw", title="mission state", topic=S),
}
# (direction, [(proportion, panel id or nested split)])
REPLAY_TREE = ("row", [
    (58, ("column", [(62, "scene"), (38, ("row", [(1, "profile_east"), (1, "profile_north"), (1, "profile_tension")]))])),
    (42, ("column", [
        (1, "tension"), (1, "ksf"), (1, "theta"), (1, "length"), (1, "winch"), (1, "middle"), (1, "helium"), (1, "superpressure"),
        (1.4, ("row", [(1, "events"), (1, "state")])),
    ])),
])

L = "/launch"
LAUNCH_PANELS = {
    "scene": dict(kind="3d", title="ascent (camera follows the rising system)", topic=f"{L}/scene",
                  follow_tf="ascent_view", follow_mode="follow-position", camera=LAUNCH_CAMERA),
    "ascent": xy_plot(
        "this ascent: tension vs top-balloon altitude",
        f"{L}/ascent.top_altitude_m[:]",
        [series(f"{L}/ascent.max_tension_kgf[:]", "max tension (kgf)"),
         series(f"{L}/ascent.allowable_tension_kgf[:]", "allowable (kgf)", "#e8a33d", True)],
        "top-balloon altitude (m)", "kgf",
    ),
    "tension": time_plot("max tension, every ascent", [series(f"{L}/state.max_tension_kgf", "max tension (kgf)"),
                         series(f"{L}/state.allowable_tension_kgf", "allowable (kgf)", "#e8a33d", True)], "kgf"),
    "altitude": time_plot("top balloon altitude", [series(f"{L}/state.top_altitude_m", "top altitude (m)")], "m"),
    "state": dict(kind="raw", title="launch step", topic=f"{L}/state"),
}
LAUNCH_TREE = ("row", [
    (60, "scene"),
    (40, ("column", [(2, "ascent"), (1, "tension"), (1, "altitude"), (1.2, "state")])),
])

E = "/ensemble/spread"
BAND = "#9aa5b1"


def band(quantity, unit):
    """min and max as thin grey lines about the median: the members' band at every instant."""
    return [
        series(f"{E}.{quantity}.median", f"median ({unit})"),
        series(f"{E}.{quantity}.min", f"min ({unit})", BAND, True),
        series(f"{E}.{quantity}.max", f"max ({unit})", BAND, True),
    ]


ENSEMBLE_PANELS = {
    "tension": time_plot("max tension over the members", band("max_tension_kgf", "kgf"), "kgf"),
    "ksf": time_plot("K_SF over the members", band("ksf", "-"), "K_SF (-)"),
    "theta": time_plot("θ(h_gnd) over the members", band("theta_ground_deg", "°"), "degrees"),
    "middle": time_plot("middle balloon altitude over the members", band("middle_altitude_m", "m"), "m"),
    "held": time_plot("members holding the target altitude",
                      [series(f"{E}.held", "held"), series(f"{E}.members", "members", REF, True)], "members"),
    "state": dict(kind="raw", title="spread now", topic=E),
}
ENSEMBLE_TREE = ("row", [
    (60, ("column", [(1, "tension"), (1, "ksf"), (1, "theta"), (1, "middle")])),
    (40, ("column", [(1, "held"), (2, "state")])),
])


# ---------------------------------------------------------------- classic (Lichtblick) format
def classic_config(p):
    if p["kind"] in ("time_plot", "xy_plot"):
        paths = []
        for s in p["lines"]:
            path = {"value": s["value"], "enabled": True, "timestampMethod": "receiveTime", "label": s["label"]}
            if s["color"]:
                path["color"] = s["color"]
            if s["dashed"]:
                path["lineSize"] = 1
            paths.append(path)
        cfg = {
            "foxglovePanelTitle": p["title"],
            "paths": paths,
            "showXAxisLabels": True,
            "showYAxisLabels": True,
            "showLegend": True,
            "legendDisplay": "floating",
            "showPlotValuesInLegend": True,
            "isSynced": p["kind"] == "time_plot",
            "xAxisVal": "timestamp" if p["kind"] == "time_plot" else "currentCustom",
            "sidebarDimension": 240,
        }
        if p["kind"] == "xy_plot":
            cfg["xAxisPath"] = {"value": p["x"], "enabled": True}
        return "Plot", cfg
    if p["kind"] == "3d":
        c = p["camera"]
        return "3D", {
            "foxglovePanelTitle": p["title"],
            "cameraState": {
                "distance": c["distance"], "perspective": True, "phi": c["phi"], "thetaOffset": c["theta_offset"],
                "targetOffset": list(c["target_offset"]), "target": [0, 0, 0], "targetOrientation": [0, 0, 0, 1],
                "fovy": FOVY_DEG, "near": 10, "far": 1000000,
            },
            "followMode": p["follow_mode"],
            "followTf": p["follow_tf"],
            "scene": {"enableStats": False, "backgroundColor": "#101820", "transforms": {"axisScale": 2000, "labelSize": 0}},
            "transforms": {"frame:world": {"visible": False}, "frame:site": {"visible": True}},
            "topics": {p["topic"]: {"visible": True}},
            "layers": {
                "grid-1km": {
                    "visible": True, "frameLocked": True, "label": "1 km grid on the ground", "instanceId": "grid-1km",
                    "layerId": "foxglove.Grid", "frameId": "site", "size": 40000, "divisions": 40, "lineWidth": 1,
                    "color": "#3a5068", "position": [0, 0, 0], "rotation": [0, 0, 0], "order": 1,
                }
            },
        }
    if p["kind"] == "log":
        return "RosOut", {"foxglovePanelTitle": p["title"], "searchTerms": [], "minLogLevel": 1, "topicToRender": p["topic"]}
    if p["kind"] == "raw":
        return "RawMessages", {"foxglovePanelTitle": p["title"], "topicPath": p["topic"], "diffEnabled": False,
                               "diffMethod": "custom", "diffTopicPath": "", "showFullMessageForDiff": False}
    raise ValueError(p["kind"])


def classic_tree(node, ids):
    if isinstance(node, str):
        return ids[node]
    direction, items = node
    if len(items) == 1:
        return classic_tree(items[0][1], ids)
    (w, first), rest = items[0], items[1:]
    total = sum(x[0] for x in items)
    return {
        "direction": direction,
        "first": classic_tree(first, ids),
        "second": classic_tree((direction, rest), ids),
        "splitPercentage": round(100 * w / total, 2),
    }


def classic(panels, tree):
    config, ids = {}, {}
    for key, p in panels.items():
        kind, cfg = classic_config(p)
        ids[key] = f"{kind}!{key}"
        config[ids[key]] = cfg
    return {"configById": config, "globalVariables": {}, "userNodes": {}, "playbackConfig": {"speed": 1},
            "layout": classic_tree(tree, ids)}


# ---------------------------------------------------------------- current Foxglove (SDK types)
def current_panel(p):
    if p["kind"] in ("time_plot", "xy_plot"):
        paths = [
            fl.PlotSeries(value=s["value"], label=s["label"], enabled=True, color=s["color"],
                          line_style="dashed" if s["dashed"] else None,
                          timestamp_method="receiveTime" if p["kind"] == "time_plot" else None)
            for s in p["lines"]
        ]
        if p["kind"] == "time_plot":
            cfg = fl.PlotConfig(paths=paths, x_axis_val="timestamp", is_synced=True, show_legend=True,
                                legend_display="floating", show_plot_values_in_legend=True, y_axis_label=p["y_label"])
        else:
            cfg = fl.PlotConfig(paths=paths, x_axis_val="currentCustom", x_axis_path=fl.PlotXAxisPath(value=p["x"], enabled=True),
                                show_legend=True, legend_display="floating", x_axis_label=p["x_label"], y_axis_label=p["y_label"])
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
                scene=fl.BaseRendererSceneSettings(background_color="#101820", enable_stats=False),
                topics={p["topic"]: fl.BaseRendererSceneUpdateTopicSettings(visible=True)},
                layers={"grid-1km": fl.BaseRendererGridLayerSettings(frame_id="site", size=40000, divisions=40,
                                                                      line_width=1, color="#3a5068")},
            ),
        )
    if p["kind"] == "log":
        return fl.LogPanel(title=p["title"], config=fl.LogConfig(topic_to_render=p["topic"], min_log_level=1))
    if p["kind"] == "raw":
        return fl.RawMessagesPanel(title=p["title"], config=fl.RawMessagesConfig(topic_path=p["topic"]))
    raise ValueError(p["kind"])


def current_tree(node, panels):
    if isinstance(node, str):
        return current_panel(panels[node])
    direction, items = node
    return fl.SplitContainer(direction=direction,
                             items=[fl.SplitItem(proportion=w, content=current_tree(n, panels)) for w, n in items])


def current(panels, tree):
    return json.loads(fl.Layout(content=current_tree(tree, panels)).to_json())


def main():
    outputs = {
        "foxglove-layout.json": classic(REPLAY_PANELS, REPLAY_TREE),
        "foxglove-launch-layout.json": classic(LAUNCH_PANELS, LAUNCH_TREE),
        "foxglove-layout.current.json": current(REPLAY_PANELS, REPLAY_TREE),
        "foxglove-launch-layout.current.json": current(LAUNCH_PANELS, LAUNCH_TREE),
        "foxglove-ensemble-layout.json": classic(ENSEMBLE_PANELS, ENSEMBLE_TREE),
        "foxglove-ensemble-layout.current.json": current(ENSEMBLE_PANELS, ENSEMBLE_TREE),
    }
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
