"""The first ``--simulate`` says it compiles (audit 11, item 9a: a fresh venv sat 40-80 s
silent on "simulating motion ...").  :func:`hymac._jit.cache_is_cold` reads the entry
kernel's numba index (one small pickle): missing, of another numba, or stamped for other
sources -> cold."""

import os
import subprocess
import sys
import textwrap

import pytest

from hymac._jit import cache_is_cold


def test_a_fresh_cache_is_cold_and_a_compiled_one_is_not(tmp_path):
    # a kernel of its own in a fresh cache directory: cold before its first call, warm after
    (tmp_path / "kern.py").write_text(textwrap.dedent("""
        from hymac._jit import cached_njit

        @cached_njit
        def twice(x):
            return 2.0 * x
    """))
    code = textwrap.dedent("""
        import sys
        sys.path.insert(0, sys.argv[1])
        import kern
        from hymac._jit import cache_is_cold
        before = cache_is_cold(kern.twice)
        kern.twice(1.5)
        print(before, cache_is_cold(kern.twice))
    """)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    first = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True,
                           text=True, env=env, timeout=300)
    assert first.stdout.split() == ["True", "False"], first.stderr
    # a new process finds the machine code on disk
    again = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True,
                           text=True, env=env, timeout=300)
    assert again.stdout.split() == ["False", "False"], again.stderr


def test_every_run_has_a_cached_entry_kernel():
    import importlib

    from hymac._jit import SafeCache
    from hymac.cli.two_input import _ENTRY_KERNELS
    for module, name in _ENTRY_KERNELS.values():
        d = getattr(importlib.import_module(f"hymac.simulation.{module}"), name)
        assert isinstance(d._cache, SafeCache), (module, name)


def test_not_ours_is_not_cold():
    assert cache_is_cold(len) is False


@pytest.mark.parametrize("cold", [True, False])
def test_the_command_says_it_compiles_only_when_cold(monkeypatch, capsys, tmp_path, cold):
    import hymac.cli.two_input as cli
    from hymac.cli import main
    monkeypatch.setattr(cli, "_kernels_cold", lambda plan, machine: cold)
    # the run itself is not needed: stop at the first simulation
    import hymac.simulation.two_input_machine as tm

    def stop(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(tm, "run_machine", stop)
    main(["two-input", "--motion", "drawing", "--points", "32", "--simulate", "1",
          "--drive", "ideal", "--no-figures", "--out", str(tmp_path / "o")])  # "interrupted"
    err = capsys.readouterr().err
    line = "compiling the simulation kernels (first run only, ~1 min)"
    assert (line in err) is cold
