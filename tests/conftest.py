"""pytest configuration: a hypothesis profile that does not depend on the machine's speed.
Helpers shared by the tests are in ``helpers.py``."""

from __future__ import annotations

from hypothesis import HealthCheck, settings

# No hypothesis test may depend on the machine's speed: no deadline per example, and no
# health check that fails when generating the examples is slow on a loaded machine.
settings.register_profile(
    "any-load", deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile("any-load")
