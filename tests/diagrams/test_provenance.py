"""The machine and package versions a run records (results differ across CPUs)."""

from importlib import metadata

from diagrams.provenance import differences, environment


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
