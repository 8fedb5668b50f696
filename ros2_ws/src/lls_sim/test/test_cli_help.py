"""Every subcommand of the two command lines prints its help (argparse formats help strings lazily,
so a stray '%' in one shows only when somebody asks for it: ``lls_sim_run --help`` once failed so)."""
import argparse

import pytest

from lls_sim.cli import sim_run
from lls_sim.rigid_body import cli as analysis


def subcommands(parser):
    actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    assert len(actions) == 1
    return sorted(actions[0].choices)


@pytest.mark.parametrize('cli, program, some', [
    (sim_run, 'lls_sim_run', {'run', 'basin', 'speeds', 'turn-range', 'mjcf'}),
    (analysis, 'lls_analysis', {'gait', 'table', 'turn'}),
])
def test_the_help_of_every_subcommand_prints(cli, program, some, capsys):
    names = subcommands(cli.build_parser())
    assert some <= set(names)
    for argv in [['--help']] + [[name, '--help'] for name in names]:
        with pytest.raises(SystemExit) as stop:
            cli.main(argv)
        assert stop.value.code == 0, argv
        text = capsys.readouterr().out
        assert text.startswith(f'usage: {program} '), (argv, text[:80])
