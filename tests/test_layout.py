"""The shipped Foxglove layout: in sync with its generator and pointing at real log fields."""

from __future__ import annotations

import json

from baornn_cli.runlog.layout import LAYOUT_FILE, layout_json
from baornn_cli.runlog.proto import LIVE_TOPIC, SCENE_TOPIC, STEP_TOPIC, step_schema_data


def _strings(node):
    if isinstance(node, dict):
        for v in node.values():
            yield from _strings(v)
        yield from node
    elif isinstance(node, list):
        for v in node:
            yield from _strings(v)
    elif isinstance(node, str):
        yield node


def test_shipped_layout_is_the_generated_one():
    """baornn_cli/foxglove-layout.json equals what layout.py builds (regenerate if this fails)."""
    assert json.loads(LAYOUT_FILE.read_text()) == json.loads(layout_json())


def test_layout_plots_fields_of_the_step_message_and_shows_scene_topics():
    """Every plotted path is a field of baornn.Step; the 3-D panel shows both scene topics."""
    from google.protobuf import descriptor_pb2

    fds = descriptor_pb2.FileDescriptorSet.FromString(step_schema_data())
    fields = {f.name for fd in fds.file for m in fd.message_type for f in m.field}
    values = [s for s in _strings(json.loads(LAYOUT_FILE.read_text())) if s.startswith(STEP_TOPIC)]
    assert values
    for v in values:
        field = v[len(STEP_TOPIC) + 1 :].split("[")[0]
        assert field in fields, v
    keys = set(_strings(json.loads(LAYOUT_FILE.read_text())))
    assert {SCENE_TOPIC, LIVE_TOPIC} <= keys
