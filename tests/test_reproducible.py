"""Same seed, same engine => the same joint trajectory as before the package was reorganised.

The golden final configurations were computed by commit b10a149 (the flat layout, before the
worlds beyond the paper were added) with ``prepare`` + ``simulate`` on the shipped iiwa and
scene, seed 7. The reorganisation, the new scene keys, self-collision and the new log fields
must not change a run of the paper's world by a single bit. Those runs are the paper's
setting, without velocity limits (``velocity_limits: false``); ``GOLDEN_LIMITED`` pins the
same runs with the default velocity limits on, from the commit that added them.
"""

import numpy as np
import pytest

from baornn_cli.inputs.config import load_run_config
from baornn_cli.sim.loop import NullSink, prepare, simulate

GOLDEN = {
    ("coal", "circle"): [0.9780394391464514, 0.3772362908575799, 0.3709675887554424,
                         -1.4547147748949691, -0.09049572430024361, 0.4632847777961921,
                         0.022693252202113448],
    ("coal", "rectangle"): [1.1431825425737212, 0.28747694690308406, 0.36405232647661356,
                            -1.1403158744421364, -0.07328988586235174, 0.2610151226745054,
                            0.011964042175833524],
    ("fcl", "circle"): [0.6259384702271688, 0.6312754442803531, 0.23038268839628934,
                        -0.5726485309761732, -0.0775152839347174, 0.10703160199633067,
                        0.012055052713979799],
    ("fcl", "rectangle"): [0.6602371876739872, 0.47833305115243724, 0.22220909003292022,
                           -0.43341772077087004, -0.04429589090450651, 0.0783177154756694,
                           -0.004039800207098628],
}  # fmt: skip
GOLDEN_LIMITED = {
    "circle": [1.0269793709791672, 0.4650216256033613, 0.3360440537764321, -1.2928850458699708,
               -0.0626008910853484, 0.4074771893460066, 0.07521282864286856],
    "rectangle": [1.208564522439534, 0.34810452692296956, 0.30032609875846283,
                  -1.0320607326189746, -0.05241696451603317, 0.2630893308158643,
                  0.0021549670607003395],
}  # fmt: skip


@pytest.mark.parametrize(("engine", "traj"), sorted(GOLDEN))
def test_final_q_equals_the_flat_layouts(engine: str, traj: str) -> None:
    """Velocity limits off (the paper's setting): the final q of the flat layout, to the bit."""
    duration = 1.0 if engine == "fcl" else 3.0
    overrides = {"traj": traj, "lambda": 0.005, "engine": engine, "duration": duration,
                 "seed": 7, "velocity_limits": False}  # fmt: skip
    result = simulate(prepare(load_run_config(None, overrides)), NullSink())
    np.testing.assert_array_equal(result.q_final, GOLDEN[engine, traj])


@pytest.mark.parametrize("traj", sorted(GOLDEN_LIMITED))
def test_final_q_with_the_default_velocity_limits(traj: str) -> None:
    """The default run (velocity limits on): the same final q as when the limits were added,
    and not the unlimited run's (the limits act on the first seconds)."""
    overrides = {"traj": traj, "lambda": 0.005, "duration": 3.0, "seed": 7}
    result = simulate(prepare(load_run_config(None, overrides)), NullSink())
    np.testing.assert_array_equal(result.q_final, GOLDEN_LIMITED[traj])
    assert not np.array_equal(result.q_final, GOLDEN["coal", traj])
