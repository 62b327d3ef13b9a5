import os
import subprocess
import sys

import pytest

from qhlab.harness import profiles


def current(profile: str, env_ci: bool) -> dict:
    code = ("from hypothesis import settings; from qhlab.harness.profiles import load; load(); "
            "s = settings.default; print(s.max_examples, s.derandomize, s.database is None)")
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    env["QHLAB_HYPOTHESIS_PROFILE"] = profile
    if env_ci:
        env["CI"] = "true"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    return {"max_examples": int(out[0]), "derandomize": out[1] == "True", "no_db": out[2] == "True"}


def test_ci_profile_is_ours_even_when_CI_is_set():
    ci = current("ci", env_ci=True)
    assert ci == {"max_examples": 25, "derandomize": True, "no_db": True}
    assert current("ci", env_ci=False) == ci


def test_nightly_is_long_with_database_and_dev_is_default():
    n = current("nightly", env_ci=False)
    assert n["max_examples"] >= 1000 and not n["no_db"] and not n["derandomize"]
    assert current("dev", env_ci=True)["max_examples"] == 50


def test_unknown_profile_is_a_clear_error():
    with pytest.raises(ValueError, match="expected one of dev, ci, nightly"):
        profiles.load("weekly")
