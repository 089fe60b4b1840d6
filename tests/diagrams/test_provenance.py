"""The machine and package versions a run records (results differ across CPUs)."""

import subprocess
from importlib import metadata

from diagrams.provenance import ROOT, code_revision, differences, environment


def test_environment_names_the_cpu_and_the_installed_versions():
    env = environment()
    assert env["cpu"] and isinstance(env["simd"], list)
    assert env["packages"]["drake"] == metadata.version("drake")
    assert env["packages"]["numpy"] == metadata.version("numpy")


def test_differences_list_what_changed_and_nothing_else():
    env = environment()
    assert differences(env, env) == [] and differences(None, env) == []
    other = {**env, "cpu": "Intel Xeon", "packages": {**env["packages"], "numpy": "1.0"}}
    changed = differences(other, env)
    assert changed == [f"cpu: Intel Xeon -> {env['cpu']}",
                       f"numpy: 1.0 -> {env['packages']['numpy']}"]


def test_the_code_revision_is_the_checkouts_head_or_none_outside_git(tmp_path):
    code = environment()["code"]
    try:
        head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        assert code is None  # an installed copy, or no git
    else:
        assert code["commit"] == head and isinstance(code["modified"], bool)
    assert code_revision(tmp_path) is None  # not a checkout


def test_other_code_is_a_difference_and_older_records_without_it_are_not():
    env = {**environment(), "code": {"commit": "a" * 40, "modified": False}}
    other = {**env, "code": {"commit": "b" * 40, "modified": True}}
    assert differences(env, other) == ["code: aaaaaaaaaa -> bbbbbbbbbb (modified)"]
    old = {k: v for k, v in env.items() if k != "code"}
    assert differences(old, other) == []
