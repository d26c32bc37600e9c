"""hunter_env.tools.timing: the recorded episode replays open loop to the same final state, and the
control-step split times every step of it."""

from dataclasses import replace

import numpy as np
import pytest

from hunter_env.interface.actions import paper_action
from hunter_env.sim.simulation import SimConfig
from hunter_env.tools import timing


@pytest.fixture(scope="module")
def recording():
    return timing.record_episode("HunterFlat-v1", seed=3)


def test_the_recording_is_the_episode(recording):
    assert recording.ctrl.shape == (recording.control_steps, 12)
    assert recording.control_steps > 100 and np.all(np.isfinite(recording.ctrl))
    again = timing.record_episode("HunterFlat-v1", seed=3)
    np.testing.assert_array_equal(again.ctrl, recording.ctrl)
    other = timing.record_episode("HunterFlat-v1", seed=3, action=paper_action())
    assert other.action == tuple(paper_action().tolist())
    assert not np.array_equal(other.ctrl[:50], recording.ctrl[:50])  # the gait's


def test_the_open_loop_replay_ends_in_the_closed_loops_state(recording):
    workload = timing.Workload(recording)
    assert workload.physics_steps == SimConfig().substeps() * recording.control_steps
    assert workload.replay_s() > 0.0 and workload.closed_loop_s() > 0.0  # both checked
    assert timing.replay_rate(recording, 0.0) > 0.0
    tampered = timing.Workload(replace(recording, ctrl=recording.ctrl + 1e-3))
    with pytest.raises(ValueError, match="open-loop replay left the recorded episode"):
        tampered.replay_s()
    assert tampered.replay_s(check=False) > 0.0
    with pytest.raises(ValueError, match="closed loop left"):
        timing.Workload(replace(recording, final_qpos=recording.final_qpos + 1e-9)).closed_loop_s()


def test_the_split_times_every_part_of_the_control_step(recording):
    split = timing.Workload(recording).split()
    assert tuple(split) == timing.SPLIT_KEYS
    assert all(v > 0.0 for v in split.values())
    # five MuJoCo steps cost more than the compiled controller and read-out
    assert split["physics_us"] > split["controller_us"] + split["readout_us"]


def test_parallel_replays_report_one_rate_each(recording):
    rates = timing.parallel_replay_rates(recording, 0.05, processes=2)
    assert len(rates) == 2 and all(r > 0.0 for r in rates)
