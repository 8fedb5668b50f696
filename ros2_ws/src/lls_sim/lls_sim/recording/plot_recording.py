"""``plot_recording``: Fig. 8 style plots and per-step metrics from an MCAP recording.

``ros2 run lls_sim plot_recording run.mcap [--out DIR]``

Writes ``fig8_stride.png`` (a steady stride: fore-aft and lateral force and
velocity, body angle, the COM path) and ``steps.csv`` into DIR (default: next
to the recording), with the same code as the standalone runner's plots.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Optional, Sequence


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog='plot_recording', description=__doc__.split('\n')[0])
    ap.add_argument('recording', help='MCAP file written by the recorder node (run_stack.sh --record), or '
                                      'its bag folder')
    ap.add_argument('--out', default=None, help='output directory (default: beside the recording)')
    args = ap.parse_args(argv)
    path = Path(args.recording)
    if path.is_dir():                     # a bag folder: its file, as recording_path names it
        path = path / f'{path.name}_0.mcap'
    if not path.is_file():
        print(f'plot_recording: no such file: {path}', file=sys.stderr)
        return 2
    import matplotlib
    matplotlib.use('Agg')
    from lls_sim.mujoco_model.metrics import step_metrics, write_steps_csv
    from lls_sim.mujoco_model.plots import figure8
    from lls_sim.recording.recording_log import load_recording

    try:
        run = load_recording(str(path))
    except ValueError as err:
        print(f'plot_recording: {err}', file=sys.stderr)
        return 1
    out = Path(args.out) if args.out else path.parent
    out.mkdir(parents=True, exist_ok=True)
    steps = step_metrics(run)
    write_steps_csv(out / 'steps.csv', steps)
    print(f'{len(run.log["t"])} ground-truth samples, {len(run.events)} gait events, {len(steps)} steps')
    if len(steps) < 8:
        print('plot_recording: fewer than 8 complete steps: no stride to plot', file=sys.stderr)
        return 1
    print(f'wrote {figure8(run, out / "fig8_stride.png")}')
    print(f'wrote {out / "steps.csv"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
