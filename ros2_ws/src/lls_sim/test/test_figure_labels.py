"""Figs. 4 and 6: every marker is in the legend, and the colour bar has round ticks."""
from types import SimpleNamespace

import numpy as np
import pytest

from lls_sim.rigid_body import figures


@pytest.fixture
def captured(monkeypatch):
    """The figure each plot function would save (kept open to inspect)."""
    figs = []
    monkeypatch.setattr(figures, '_save', lambda fig, path: figs.append(fig) or path)
    yield figs
    for fig in figs:
        figures.plt.close(fig)


def _map(n=9, top=1.7234):
    x = np.linspace(-1.0, 1.0, n)
    z = np.add.outer(x, x) * (top / 2) + top / 2          # 0 .. top, crosses 1
    z[0, -1] = np.nan                                      # one grid point without a gait
    return x, z


def _legend_texts(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def _colorbar_ticks(fig):
    return [t for ax in fig.axes[1:] for t in ax.get_yticks()]


def assert_round(ticks):
    ticks = np.asarray(ticks)
    assert len(ticks) >= 4
    step = np.diff(ticks)
    assert np.allclose(step, step[0])
    # a step of 1, 2, 2.5 or 5 times a power of ten, and ticks on its multiples
    mantissa = step[0] / 10 ** np.floor(np.log10(step[0]))
    assert any(np.isclose(mantissa, m) for m in (1, 2, 2.5, 5)), ticks
    assert np.allclose(ticks / step[0], np.round(ticks / step[0])), ticks
    assert np.isclose(ticks, 1.0).any(), ticks            # the stability threshold is a tick


def test_fig4_legend_names_the_red_curve_the_blanks_and_the_star(captured):
    x, z = _map()
    cop = SimpleNamespace(d1s=x * 0.015, d2s=x * 0.015, max_eig=z, v=0.5, beta=1.0)
    figures.plot_cop_map(cop, 'unused.png', chosen=(-0.0075, -0.005))
    fig, = captured
    texts = _legend_texts(fig.axes[0])
    assert texts == ['|eigenvalue| = 1: stable on the darker side', 'no periodic gait found',
                     "the paper's COP (d1, d2) = (-7.5, -5) mm"]
    assert_round(_colorbar_ticks(fig))


def test_fig6_legend_names_the_red_curve_and_the_speed_lines(captured):
    x, z = _map(top=1.6)
    z[0, -1] = 1.2                                         # every gait found: no blank entry
    v = np.add.outer(np.linspace(1.2, 0.6, x.size), np.zeros(x.size))
    surface = SimpleNamespace(deltas=np.linspace(0.05, 0.4, x.size), betas=np.linspace(1.0, 1.14, x.size),
                              field=lambda name: v)
    figures.plot_surface(surface, z, 'unused.png', 'Fig. 6')
    fig, = captured
    assert _legend_texts(fig.axes[0]) == ['|eigenvalue| = 1: stable on the darker side',
                                          'speed v of the periodic gait [m/s]']
    assert_round(_colorbar_ticks(fig))


@pytest.mark.parametrize('hi', [1.5, 1.7234, 2.1, 2.95, 3.0])
def test_levels_and_ticks_are_round_and_cover_the_data(hi):
    levels = figures.nice_levels(hi)
    assert levels[0] == 0.0 and levels[-1] >= hi - 1e-9 and 15 <= len(levels) <= 32
    assert_round(figures.nice_ticks(levels))
