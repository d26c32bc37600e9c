"""The README's quick start: exactly two commands, and CI runs the test command verbatim."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def quick_start_commands() -> list[str]:
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    block = re.search(r"```bash\n(.*?)```", section, flags=re.S).group(1)
    return [line.strip() for line in block.splitlines() if line.strip()]


def test_quick_start_has_two_commands_each_doing_its_own_setup():
    main, tests = quick_start_commands()
    assert main == "pip install -e . && evolve run configs/yaw.yaml"
    assert tests.startswith("pip install -e ") and tests.endswith("&& pytest")


def test_ci_runs_the_readme_test_command_verbatim():
    _, tests = quick_start_commands()
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert tests in [line.strip() for line in ci]


def locked_versions() -> dict[str, str]:
    """name -> version pinned by .ci/requirements.lock."""
    pins = {}
    for line in (ROOT / ".ci" / "requirements.lock").read_text().splitlines():
        if "==" in line and not line.startswith("#"):
            name, pinned = line.split("==", 1)
            pins[name.strip().lower()] = pinned.split(";", 1)[0].strip()
    return pins


#: the installed releases that decide what the README's example prints
RESULT_DISTRIBUTIONS = ("mujoco", "numpy", "numba", "gymnasium")


def test_the_lock_pins_every_result_deciding_release_and_the_readme_says_how_to_install_it():
    pins = locked_versions()
    assert set(RESULT_DISTRIBUTIONS) <= set(pins)
    readme = (ROOT / "README.md").read_text()
    assert 'pip install -r .ci/requirements.lock -e ".[test]"' in readme


def test_the_readme_env_example_prints_what_the_readme_says(capsys):
    """Run the README's env example; under the lock's releases it prints the README's values
    (S_t to the two decimals shown, is_success, fell). Elsewhere it only has to run."""
    from importlib.metadata import version

    readme = (ROOT / "README.md").read_text()
    section = readme.split("## The environment", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, flags=re.S).group(1)
    shown = re.search(r"print\(.*\)\s*#\s*(.+)", code).group(1).split()
    exec(compile(code, "README.md", "exec"), {})
    printed = capsys.readouterr().out.split()
    assert len(printed) == len(shown) == 3
    assert printed[1:] in (["True", "False"], ["False", "True"], ["False", "False"])
    pins = locked_versions()
    differ = {d: (version(d), pins[d]) for d in RESULT_DISTRIBUTIONS if version(d) != pins[d]}
    if differ:
        pytest.skip(
            "the README's example values come from the lock's releases; installed vs locked: "
            + ", ".join(f"{d} {now} vs {then}" for d, (now, then) in differ.items())
            + ' (pip install -r .ci/requirements.lock -e ".[test]")'
        )
    assert [f"{float(printed[0]):.2f}", *printed[1:]] == shown
