"""Sweeps on the local pool and on a Dask cluster, and their resumable CSV (lls_sim.sweep)."""
import csv
import math

import pytest

from lls_sim.mujoco_model.speed_sweep import COLUMNS, speed_sweep
from lls_sim.sweep.checkpoint import CsvCheckpoint
from lls_sim.sweep.executor import run_tasks


def _power(x, n):
    return x ** n


def test_the_local_pool_returns_the_results_in_task_order():
    args = [(x, 3) for x in range(9)]
    assert run_tasks(_power, args, workers=2) == [x ** 3 for x in range(9)]
    assert run_tasks(_power, args, workers=1) == [x ** 3 for x in range(9)]


def test_a_checkpoint_keeps_its_rows_and_drops_a_row_cut_short(tmp_path):
    path = tmp_path / "sweep.csv"
    ck = CsvCheckpoint(path, ("a", "b"))
    ck.add(0, (1.5, "x"))
    ck.add(2, (2.5, "y"))
    with path.open("a") as fh:
        fh.write("3,9.")                      # an interrupted write: no end of line
    again = CsvCheckpoint(path, ("a", "b"))
    assert again.done(0) and again.done(2) and not again.done(1) and not again.done(3)
    assert again.rows[2] == {"task": "2", "a": "2.5", "b": "y"}
    assert path.read_text() == "task,a,b\n0,1.5,x\n2,2.5,y\n"
    with pytest.raises(ValueError, match="not a checkpoint of this sweep"):
        CsvCheckpoint(path, ("a", "c"))


def test_an_interrupted_speed_sweep_resumes_with_only_the_missing_runs(tmp_path, monkeypatch):
    first = speed_sweep([0.9, 1.1], ["robot"], 1.0, tmp_path, workers=1)
    with (tmp_path / "speed_range.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["task", *COLUMNS] and len(rows) == 3
    # Lose the second run, as an interruption would, then resume: one run is made, the other read back.
    (tmp_path / "speed_range.csv").write_text("\n".join(",".join(r) for r in rows[:2]) + "\n")
    made = []
    import lls_sim.mujoco_model.speed_sweep as sweep_module
    real = sweep_module.run_speed_trial
    monkeypatch.setattr(sweep_module, "run_speed_trial", lambda trial: made.append(trial) or real(trial))
    again = speed_sweep([0.9, 1.1], ["robot"], 1.0, tmp_path, workers=1)
    assert [t.commanded for t in made] == [1.1]
    assert again == first


def test_a_sweep_through_a_dask_local_cluster_gives_the_local_pools_results(tmp_path):
    distributed = pytest.importorskip("distributed")
    local = speed_sweep([0.8, 1.2], ["robot", "paper"], 1.5, tmp_path / "local", workers=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=50) as cluster:
        remote = speed_sweep([0.8, 1.2], ["robot", "paper"], 1.5, tmp_path / "dask",
                             scheduler=cluster.scheduler_address)
    assert len(remote) == 4 and all(math.isfinite(r.mean_speed) for r in remote)
    assert remote == local
    assert (tmp_path / "dask" / "speed_range.csv").read_text().count("\n") == 5
