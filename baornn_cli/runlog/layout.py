"""The Foxglove layout shipped with baornn: a 3-D view and plots of every run log.

Import ``baornn_cli/foxglove-layout.json`` once in Foxglove (Layouts → Import from file) and
any ``baornn run`` log opens ready to watch: the arm, obstacle, reference and executed paths
and the closest-point segment in 3-D (fixed frame ``world``; moving obstacles move with their
``/tf`` frames), the tracking error, the distances (minimum, per obstacle, self) and the
joint angles from ``/baornn/step``. ``baornn layout -o FILE`` writes it.
"""

from __future__ import annotations

from pathlib import Path

import foxglove.layouts as fl

from baornn_cli.runlog.proto import LIVE_TOPIC, SCENE_TOPIC, STEP_TOPIC

LAYOUT_FILE = Path(__file__).resolve().parents[1] / "foxglove-layout.json"
JOINTS_PLOTTED = 7  # a series per joint; extra joints of another robot are simply absent
OBSTACLES_PLOTTED = 3  # per-obstacle distances, metadata ``obstacle_names`` order; absent ones too
TASKS_PLOTTED = 2  # per-task errors of a run of several tasks; absent in a run of one


def _series(field: str, label: str) -> fl.PlotSeries:
    return fl.PlotSeries(value=f"{STEP_TOPIC}.{field}", label=label, timestamp_method="receiveTime")


def build_layout() -> fl.Layout:
    """Return the layout: 3-D panel left, error / distance / joint plots right."""
    three_d = fl.ThreeDeePanel(
        title="arm, obstacle and paths",
        config=fl.ThreeDeeConfig(
            follow_tf="world",
            fixed_frame="world",
            follow_mode="follow-none",
            topics={
                SCENE_TOPIC: fl.BaseRendererSceneUpdateTopicSettings(visible=True),
                LIVE_TOPIC: fl.BaseRendererSceneUpdateTopicSettings(visible=True),
            },
        ),
    )
    error = fl.PlotPanel(
        title="tracking error [m]",
        config=fl.PlotConfig(
            paths=[
                _series("error", "||x_ref - x_ee|| (several tasks: their sum)"),
                *(_series(f"task_error[{j}]", f"task {j + 1}") for j in range(TASKS_PLOTTED)),
            ],
            show_legend=True,
        ),
    )
    distance = fl.PlotPanel(
        title="distances [m]",
        config=fl.PlotConfig(
            paths=[
                _series("min_distance", "min link-obstacle distance"),
                *(
                    _series(f"obstacle_distances[{i}]", f"obstacle {i + 1}")
                    for i in range(OBSTACLES_PLOTTED)
                ),
                _series("self_distance", "self distance (--self-collision)"),
                _series("arm_distance", "arm-arm distance (several robots)"),
            ],
            show_legend=True,
        ),
    )
    joints = fl.PlotPanel(
        title="joint angles [rad]",
        config=fl.PlotConfig(
            paths=[_series(f"q[{i}]", f"q{i + 1}") for i in range(JOINTS_PLOTTED)],
            show_legend=True,
        ),
    )
    plots = fl.SplitContainer(
        direction="column",
        items=[fl.SplitItem(proportion=1, content=p) for p in (error, distance, joints)],
    )
    return fl.Layout(
        content=fl.SplitContainer(
            direction="row",
            items=[
                fl.SplitItem(proportion=3, content=three_d),
                fl.SplitItem(proportion=2, content=plots),
            ],
        )
    )


def layout_json() -> str:
    """The layout as Foxglove's JSON."""
    return build_layout().to_json()
