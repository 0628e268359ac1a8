"""The trainer's thread cap sees the cores other processes keep busy now, not a minute ago."""

import os
import subprocess
import sys

import pytest

from fishmj.training.threads import _cpu_times, busy_cpus, free_cores


def test_cpu_times_parse_proc_stat(tmp_path):
    stat = tmp_path / "stat"
    stat.write_text(
        "cpu  100 0 50 800 50 0 0 0 0 0\ncpu0 50 0 25 400 25 0 0 0 0 0\n"
        "cpu1 50 0 25 400 25 0 0 0 0 0\nintr 1 2 3\n"
    )
    assert _cpu_times(str(stat)) == (150, 1000, 2)


def test_unreadable_stat_falls_back_to_the_load_average(tmp_path):
    assert busy_cpus(0.01, str(tmp_path / "missing")) == os.getloadavg()[0]


@pytest.mark.skipif(
    not os.path.exists("/proc/stat") or len(os.sched_getaffinity(0)) < 2,
    reason="needs Linux's /proc/stat and two cores",
)
def test_a_spinning_process_takes_a_core():
    spin = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        assert busy_cpus(0.5) > 0.7
        assert free_cores() < len(os.sched_getaffinity(0))
    finally:
        spin.kill()
        spin.wait()
