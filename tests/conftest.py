"""Shared test configuration: headless plotting, and the hypothesis profiles of the fuzz suites.

Fuzz suites (``tests/*/test_fuzz_*.py``) run the ``fast`` profile in ``make test``. Their
``@pytest.mark.slow`` twins run the ``full`` profile in ``make test-all``. To fuzz longer, set
``MAXACCEL_FUZZ_EXAMPLES`` (examples per property), e.g.
``MAXACCEL_FUZZ_EXAMPLES=5000 .venv/bin/python -m pytest -m "" tests -k fuzz``.
"""

import os

from hypothesis import HealthCheck, settings

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

#: examples per property: a quick subset by default, the full suite in ``make test-all``
FUZZ_FAST_EXAMPLES = 25
FUZZ_FULL_EXAMPLES = int(os.environ.get("MAXACCEL_FUZZ_EXAMPLES", "400"))

_COMMON = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
           "derandomize": True, "database": None}
settings.register_profile("fast", max_examples=FUZZ_FAST_EXAMPLES, **_COMMON)
settings.register_profile("full", max_examples=FUZZ_FULL_EXAMPLES, **_COMMON)
settings.load_profile("fast")
