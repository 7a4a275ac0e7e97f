"""Shared test settings.

Hypothesis runs without deadlines (CI machines are noisy; timing is never
asserted) and with a bounded number of examples so the suite fits CI's budget.
The development loop ``pytest -m "not slow"`` leaves out the long end-to-end
and brute-force tests and runs hypothesis with fewer examples (the "quick"
profile); CI runs everything with the default profile.
"""

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "default",
    deadline=None,
    max_examples=100,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("thorough", deadline=None, max_examples=2000, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("quick", deadline=None, max_examples=15, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("LTLPLAN_HYPOTHESIS_PROFILE", "default"))


def pytest_configure(config):
    # the quick loop (-m "not slow") also draws fewer examples, unless a profile was asked for by name
    if "not slow" in (config.getoption("markexpr") or "") and "LTLPLAN_HYPOTHESIS_PROFILE" not in os.environ:
        settings.load_profile("quick")
