"""Bad input gets a clear error naming the value."""
import math

import pytest

from lls_sim.rigid_body.cli import main
from lls_sim.rigid_body.params import LLSParams, ModelConventions
from lls_sim.rigid_body.periodic_gait import find_periodic_gait
from lls_sim.rigid_body.return_map import ReturnMap
from lls_sim.rigid_body.sweeps import check_grid, compute_gait_surface


@pytest.mark.parametrize("field,value", [("k", -315.0), ("m", 0.0), ("I", float("nan")), ("c", -1.0), ("l_dev", 0.2)])
def test_params_validation(field, value):
    with pytest.raises(ValueError, match=rf"LLSParams\.{field}.*{value!r}" if not math.isnan(value) else field):
        LLSParams(**{field: value})


@pytest.mark.parametrize("beta", [0.0, -0.3, math.pi / 2, 2.0])
def test_touchdown_angle_outside_range(beta):
    with pytest.raises(ValueError, match="beta_td"):
        find_periodic_gait(ReturnMap(), beta, 0.16)


def test_empty_grid():
    with pytest.raises(ValueError, match="betas is empty"):
        compute_gait_surface([], [0.1], progress=None)
    with pytest.raises(ValueError, match="deltas"):
        check_grid("deltas", [float("nan")])


def test_conventions_validation():
    with pytest.raises(ValueError, match="damper_on"):
        ModelConventions(damper_on="both")


def test_cli_runs_and_rejects(capsys):
    assert main(["scale", "--json"]) == 0
    assert '"scaled"' in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["surface", "--n", "0"])
    assert main(["gait", "--beta", "2.0"]) == 2
    assert "beta_td" in capsys.readouterr().err
