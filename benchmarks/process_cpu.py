"""CPU time of a process, from /proc (Linux), for the benchmarks that print a process's CPU use."""
import os
from pathlib import Path


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of process ``pid`` so far [s] (all its threads)."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def machine_cpu_times() -> tuple:
    """(steal, total) CPU time of the whole machine so far [clock ticks], from /proc/stat's cpu line.

    Steal is the time the hypervisor ran something else while this VM wanted the CPU: a real-time
    figure measured while it is high says more about the host than about the code.
    """
    fields = [int(v) for v in Path('/proc/stat').read_text().split('\n', 1)[0].split()[1:9]]
    return fields[7], sum(fields)


def steal_share(before: tuple, after: tuple) -> float:
    """The share of the machine's CPU time stolen between two :func:`machine_cpu_times` readings."""
    total = after[1] - before[1]
    return (after[0] - before[0]) / total if total > 0 else 0.0
