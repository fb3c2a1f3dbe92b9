"""Under CI (CI=true), litmus's own property tests run derandomised: the same examples on every run, so a
red CI always means a change broke something, never that a new random example was drawn. Exploration
happens in development runs, where hypothesis's database keeps every failure it finds for replay."""

from __future__ import annotations

import os

from hypothesis import Phase, settings

# no explain phase: on a slow reference test it can take minutes and CI prints the failing example anyway
settings.register_profile("litmus-self-ci", derandomize=True, database=None, deadline=None, print_blob=True,
                          phases=(Phase.explicit, Phase.reuse, Phase.generate, Phase.target, Phase.shrink))
if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
    settings.load_profile("litmus-self-ci")
