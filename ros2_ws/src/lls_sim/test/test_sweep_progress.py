"""The sweeps' progress: a tqdm bar with an ETA on a terminal, one plain line in a log."""
import io
import re

import pytest

from lls_sim.rigid_body import sweeps


class TerminalStream(io.StringIO):
    def isatty(self):
        return True


def _square(x):
    return x * x


def test_on_a_terminal_a_bar_counts_the_rows_with_an_eta():
    stream = TerminalStream()
    results = sweeps._run_rows(_square, [(i,) for i in range(5)], 1, 'COP map', stream)
    assert results == [0, 1, 4, 9, 16]
    text = stream.getvalue()
    # tqdm's line: "COP map: 100%|####| 5/5 [00:00<00:00, 1234.5row/s]" (elapsed<remaining)
    final = text.split('\r')[-1]
    assert re.search(r'COP map: 100%\|.*\| 5/5 \[\d\d:\d\d<\d\d:\d\d, .*row/s\]', final), repr(text)
    assert text.count('\r') >= 2          # redrawn in place on the terminal


def test_in_a_log_no_carriage_returns_and_one_summary_line():
    stream = io.StringIO()               # not a terminal
    sweeps._run_rows(_square, [(i,) for i in range(7)], 1, 'gait surface', stream)
    text = stream.getvalue()
    assert '\r' not in text
    lines = text.splitlines()
    assert len(lines) == 1 and re.fullmatch(r'gait surface: 7/7 rows in \d+\.\d s', lines[0]), repr(text)


def _fail_on_three(x):
    if x == 3:
        raise RuntimeError('row 3 failed')
    return x


def test_a_failed_sweep_says_how_far_it_got():
    stream = io.StringIO()
    with pytest.raises(RuntimeError, match='row 3'):
        sweeps._run_rows(_fail_on_three, [(i,) for i in range(6)], 1, 'COP map', stream)
    assert re.fullmatch(r'COP map: 3/6 rows in \d+\.\d s\n', stream.getvalue())


def test_progress_none_is_silent(capsys):
    sweeps._run_rows(_square, [(1,), (2,)], 1, 'COP map', None)
    captured = capsys.readouterr()
    assert captured.out == '' and captured.err == ''


def test_the_process_pool_path_counts_every_row():
    stream = io.StringIO()
    results = sweeps._run_rows(_square, [(i,) for i in range(4)], 2, 'COP map', stream)
    assert results == [0, 1, 4, 9]
    assert stream.getvalue().startswith('COP map: 4/4 rows in ')
