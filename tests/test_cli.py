"""`lerobot-hdpl`: every subcommand is wired and its --help renders.

argparse formats help strings lazily with %-formatting, so a literal "%" in a help text (an f-string
printing a fraction as "35%") only fails when a user asks for --help; this catches it.
"""

from __future__ import annotations

import pytest

from lerobot_hdpl.cli import DESCRIPTION, SUBCOMMANDS, main


def test_top_level_help_lists_every_subcommand(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = " ".join(capsys.readouterr().out.split())
    assert DESCRIPTION in out
    for command, (_, help_text) in SUBCOMMANDS.items():
        assert f"{command} {help_text}" in out


@pytest.mark.parametrize("command", sorted(SUBCOMMANDS))
def test_subcommand_help_renders(command, capsys):
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: lerobot-hdpl {command}")
    assert SUBCOMMANDS[command][1] in " ".join(out.split())  # the description, unwrapped


def test_reproduce_help_states_the_anneal_fractions(capsys):
    from lerobot_hdpl.reproduce import ANNEAL_FRACTION, ANNEAL_HOLD_FRACTION

    with pytest.raises(SystemExit):
        main(["reproduce", "--help"])
    out = " ".join(capsys.readouterr().out.split())  # argparse wraps lines
    assert f"for the first {ANNEAL_HOLD_FRACTION:.0%} of the steps" in out
    assert f"over the next {ANNEAL_FRACTION:.0%}" in out
