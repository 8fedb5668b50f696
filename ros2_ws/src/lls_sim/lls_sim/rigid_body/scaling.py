"""Dynamic scaling of an LLS parameter set between body masses (paper Section II-A, Table I).

Geometric similarity (constant density): every length scales as
``L ~ m^(1/3)``.  Froude (dynamic) similarity (same ``v^2 / (g L)``): times
scale as ``sqrt(L / g)``, so frequencies ``~ m^(-1/6)``, speeds ``~ m^(1/6)``;
forces scale with weight ``m g``, so a spring stiffness (force / length)
``~ m^(2/3)``; yaw inertia ``~ m L^2 ~ m^(5/3)``; a damping (force / speed)
``~ m^(5/6)``.  (Alexander; Clark et al., the paper's refs [14], [15].)
"""
from __future__ import annotations

from dataclasses import dataclass

from .params import LLSParams, TableIColumn, _check_positive


@dataclass(frozen=True)
class ScaleFactors:
    """Multipliers taking a quantity at mass m_from to mass m_to."""

    mass: float
    length: float
    time: float

    @property
    def frequency(self) -> float:
        return 1.0 / self.time

    @property
    def speed(self) -> float:
        return self.length / self.time

    @property
    def inertia(self) -> float:
        return self.mass * self.length**2

    @property
    def stiffness(self) -> float:
        return self.mass / self.time**2

    @property
    def damping(self) -> float:
        return self.mass / self.time


def scale_factors(m_from: float, m_to: float) -> ScaleFactors:
    """Geometric + Froude similarity factors between two body masses."""
    a = _check_positive("scale_factors", "m_from", m_from)
    b = _check_positive("scale_factors", "m_to", m_to)
    r = b / a
    length = r ** (1.0 / 3.0)
    return ScaleFactors(mass=r, length=length, time=length**0.5)


def scale_table_column(col: TableIColumn, m_to: float) -> TableIColumn:
    """Scale one Table I column to body mass ``m_to`` (the robot column from the cockroach one)."""
    f = scale_factors(col.mass, m_to)
    return TableIColumn(
        mass=col.mass * f.mass,
        inertia=col.inertia * f.inertia,
        leg_length=col.leg_length * f.length,
        stiffness=col.stiffness * f.stiffness,
        stride_frequency=col.stride_frequency * f.frequency,
    )


def scale_params(p: LLSParams, m_to: float) -> LLSParams:
    """Scale a full LLS parameter set to body mass ``m_to``."""
    f = scale_factors(p.m, m_to)
    return LLSParams(
        m=p.m * f.mass,
        I=p.I * f.inertia,
        k=p.k * f.stiffness,
        c=p.c * f.damping,
        l0=p.l0 * f.length,
        l_dev=p.l_dev * f.length,
        d1=p.d1 * f.length,
        d2=p.d2 * f.length,
    )
