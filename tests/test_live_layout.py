"""The shipped Foxglove layouts: current, and pointing at topics and fields the run really has."""

from __future__ import annotations

import json
from importlib import resources

import pytest

pytest.importorskip("foxglove")

from jsbsim_wake.cli.layout import scenario_layout  # noqa: E402
from jsbsim_wake.record import cdr  # noqa: E402
from jsbsim_wake.record.encode import RunLayout  # noqa: E402
from jsbsim_wake.record.topics import SchemaName  # noqa: E402
from jsbsim_wake.scenario import bundled_scenarios, load_scenario  # noqa: E402


def _panels(node):
    if node.get("type") == "panel":
        yield node
    for item in node.get("items", []):
        yield from _panels(item["content"])


def _fields(schema: SchemaName) -> set[str]:
    lines = cdr.schema_text(schema).decode().split("=" * 80)[0].splitlines()
    return {line.split()[1] for line in lines if line and not line.startswith("#")}


@pytest.mark.parametrize("name", sorted(bundled_scenarios()))
def test_the_shipped_layout_is_the_generated_one_and_names_real_topics(name):
    scenario = load_scenario(name)
    text = scenario_layout(scenario)
    shipped = resources.files("jsbsim_wake").joinpath("layouts", f"{name}.json").read_text()
    assert text == shipped, f"regenerate: jsbsim-wake layout {name} --out jsbsim_wake/layouts/{name}.json"

    names = tuple(a.name for a in scenario.aircraft)
    leader_index = tuple(-1 if a.leader is None else names.index(a.leader) for a in scenario.aircraft)
    topics = dict(RunLayout(names, leader_index, 0, {}, {}).topics())
    panels = {p["panelType"]: p for p in _panels(json.loads(text)["content"])}
    assert set(panels) == {"ThreeDee", "Map", "Plot"}
    three_d = panels["ThreeDee"]["config"]
    assert three_d["followTf"] in names and set(three_d["topics"]) == {"/scene", "/scene/aircraft",
                                                                            "/scene/vortices"}
    assert panels["Map"]["config"]["followTopic"] in topics
    plots = [p for p in _panels(json.loads(text)["content"]) if p["panelType"] == "Plot"]
    assert len(plots) == 2 * sum(k >= 0 for k in leader_index)
    for plot in plots:
        for series in plot["config"]["paths"]:
            topic, field = series["value"].rsplit(".", 1)
            assert field in _fields(SchemaName(topics[topic])), series["value"]
