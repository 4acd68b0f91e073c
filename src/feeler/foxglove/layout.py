"""The Foxglove layout shipped as ``docs/foxglove/feeler.json``, built with the SDK's
``foxglove.layouts`` types.

A 3D panel in the ``world`` frame (the scene, the whiskers, the belief and both poses; the
camera follows the ``belief`` frame), a plot of the texture probabilities, the event log and
the raw probabilities. Regenerate the file with::

    python -m feeler.foxglove.layout docs/foxglove/feeler.json
"""

from __future__ import annotations

import json
import sys

__all__ = ["layout", "layout_json", "main"]


def layout():
    """The layout (a ``foxglove.layouts.Layout``)."""
    import foxglove.layouts as fl

    topics = {
        "/scene": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
        "/whiskers": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
        "/pose/truth": fl.BaseRendererPoseTopicSettings(visible=True, type="arrow",
                                                        color="#2ca02cff"),
        "/pose/belief": fl.BaseRendererPoseTopicSettings(visible=True, type="arrow",
                                                         color="#1f77b4ff"),
        "/belief/particles": fl.BaseRendererPointCloudTopicSettings(
            visible=True, point_size=3.0, color_mode="colormap", color_field="weight",
            color_map="turbo"),
        "/belief/gaussians": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
        "/belief/grid": fl.BaseRendererGridTopicSettings(
            visible=True, color_mode="gradient", color_field="probability",
            gradient=("#00000000", "#ff7f0eff"), frame_locked=False),
        "/map/learned": fl.BaseRendererGridTopicSettings(
            visible=True, color_mode="colormap", color_field="best", color_map="turbo",
            frame_locked=False),
    }
    scene = fl.ThreeDeePanel(title="arena", config=fl.ThreeDeeConfig(
        topics=topics, follow_tf="world", follow_mode="follow-none",
        camera_state=fl.ThreeDeeCameraState(distance=4.0, perspective=False, phi=0.0,
                                            target=(1.25, 1.25, 0.0))))
    probs = fl.PlotPanel(title="texture probabilities", config=fl.PlotConfig(paths=[
        fl.PlotSeries(value="/texture/probabilities.probabilities[0]", enabled=True,
                      label="class 0", timestamp_method="receiveTime"),
        fl.PlotSeries(value="/texture/probabilities.probabilities[1]", enabled=True,
                      label="class 1", timestamp_method="receiveTime"),
        fl.PlotSeries(value="/texture/probabilities.probabilities[2]", enabled=True,
                      label="class 2", timestamp_method="receiveTime"),
    ], show_legend=True, min_y_value=0.0, max_y_value=1.0))
    log = fl.LogPanel(title="events", config=fl.LogConfig(topic_to_render="/log"))
    raw = fl.RawMessagesPanel(title="latest window",
                              config=fl.RawMessagesConfig(topic_path="/texture/probabilities"))
    right = fl.SplitContainer(direction="column", items=[
        fl.SplitItem(proportion=2, content=probs), fl.SplitItem(proportion=1, content=log),
        fl.SplitItem(proportion=1, content=raw)])
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=2, content=scene), fl.SplitItem(proportion=1, content=right)]))


#: The SDK's panel types as a layout file of the Foxglove app names them.
_APP_PANEL = {"ThreeDee": "3D", "Plot": "Plot", "Log": "RosOut", "RawMessages": "RawMessages"}


def _app_tree(node: dict, configs: dict[str, dict]) -> str | dict:
    """A node of the SDK's layout as the app's layout tree (binary splits); fills ``configs``
    (``panel id -> config``)."""
    if node["type"] == "panel":
        pid = f"{_APP_PANEL[node['panelType']]}!{len(configs) + 1}"
        configs[pid] = {**node.get("config", {}), "foxglovePanelTitle": node.get("title", "")}
        return pid
    items = node["items"]
    first, rest = items[0], items[1:]
    total = sum(i["proportion"] for i in items)
    second = rest[0]["content"] if len(rest) == 1 else {
        "type": "split", "direction": node["direction"], "items": rest}
    direction = "row" if node["direction"] == "row" else "column"
    return {"first": _app_tree(first["content"], configs),
            "second": _app_tree(second, configs), "direction": direction,
            "splitPercentage": round(100 * first["proportion"] / total, 1)}


def layout_json() -> str:
    """The layout as a layout file of the Foxglove app (``configById`` and the ``layout``
    tree, what *Import from file* reads), the panels' configurations as the SDK writes them;
    indented JSON text ending in a newline."""
    sdk = json.loads(layout().to_json())
    configs: dict[str, dict] = {}
    tree = _app_tree(sdk["content"], configs)
    doc = {"configById": configs, "globalVariables": {}, "userNodes": {},
           "playbackConfig": {"speed": 1.0}, "layout": tree}
    return json.dumps(doc, indent=2, sort_keys=True) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write the layout to the file named by the one argument (``-``: standard output)."""
    args = sys.argv[1:] if argv is None else list(argv)
    if len(args) != 1:
        print("usage: python -m feeler.foxglove.layout OUT.json", file=sys.stderr)
        return 2
    if args[0] == "-":
        sys.stdout.write(layout_json())
        return 0
    from feeler._files import atomic_write

    with atomic_write(args[0]) as fh:
        fh.write(layout_json())
    return 0


if __name__ == "__main__":
    sys.exit(main())
