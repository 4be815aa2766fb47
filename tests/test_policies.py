"""The policy registry and the CLI's error path."""

import pytest

from step_sim import cli
from step_sim.errors import UnknownNameError
from step_sim.policies import make_policy, policy_names


def test_unknown_policy_lists_registered_names():
    with pytest.raises(UnknownNameError) as info:
        make_policy("telepathy")
    message = str(info.value)
    for name in policy_names():
        assert name in message


def test_cli_bench_unknown_target_exits_2_with_message(capsys):
    code = cli.main(["bench", "warp-drive"])
    assert code == 2
    err = capsys.readouterr().err
    assert "warp-drive" in err and "packing" in err and "sim" in err
