"""Hypothesis's examples must not depend on which modules are loaded, before or after collection (plugin.py)."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

PROBE = textwrap.dedent("""
    import sys
    from hypothesis.internal.conjecture import providers
    import conformance.plugin as plugin
    import conformance.feature_scenes, conformance.suite.test_diffuse  # what collection loads
    providers._get_local_constants()
    sys.path.insert(0, sys.argv[2])
    if sys.argv[1] == "loaded-then-freeze":
        import litmus_lazy_module  # loaded before the freeze, like the command line's own modules
    if sys.argv[1] != "plain":
        assert plugin.freeze_hypothesis_constants()
        assert 127.9999 in providers._get_local_constants().floats  # a literal of conformance.strategies
    import litmus_lazy_module  # a module a test imports lazily, with a literal of its own
    print(any(abs(f - 0.123456789125) < 1e-15 for f in providers._get_local_constants().floats))
""")


def _sees_lazy_literal(mode: str, tmp_path: Path) -> bool:
    (tmp_path / "litmus_lazy_module.py").write_text("THRESHOLD = 0.123456789125\n")
    out = subprocess.run([sys.executable, "-c", PROBE, mode, str(tmp_path)], capture_output=True, text=True,
                         timeout=120, check=True)
    return out.stdout.strip() == "True"


def test_hypothesis_constants_are_frozen_after_collection(tmp_path: Path) -> None:
    # without the freeze a lazily imported module's literal joins hypothesis's draws (the test can fail)...
    assert _sees_lazy_literal("plain", tmp_path)
    # ...with it, the set stays what it was when collection finished
    assert not _sees_lazy_literal("freeze", tmp_path)
    # ...and holds only the scene domain's literals, whatever else was loaded before
    assert not _sees_lazy_literal("loaded-then-freeze", tmp_path)


RUN_AFTER_IMPORT = textwrap.dedent("""
    import sys
    from hypothesis import settings
    settings.load_profile("default")  # no health check suppressed, as where litmus fixtures reads the examples
    import conformance.suite.test_two_sided  # decorated now: its settings are the default profile's
    from conformance.commands import main
    sys.exit(main(["run", "--backend", "oracle", "--profile", "dev", "--features", "two_sided", "--report",
                   sys.argv[1], "-n", "0"]))
""")


def test_a_run_imports_the_suite_afresh_under_its_own_profile(tmp_path: Path) -> None:
    # a suite module already imported under other settings (litmus fixtures, an earlier run in process) would
    # keep them: hypothesis's function-scoped-fixture health check would fail every test that takes `litmus`
    out = subprocess.run([sys.executable, "-c", RUN_AFTER_IMPORT, str(tmp_path / "r")], capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, (out.stdout + out.stderr)[-2000:]
    assert "4 tests passed, 0 failed" in out.stdout
