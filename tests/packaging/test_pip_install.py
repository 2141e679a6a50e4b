"""`pip install .` as a user runs it (docs/python.md): a fresh venv with Debian's site packages,
the source tree installed with --no-build-isolation (offline), then `import lbmpc` and an example
from outside the tree, and the type stubs seen by a type checker (mypy) through the installed
package. The extension is the suite's own build (LBMPC_CMAKE_BUILD_DIR, see setup.py), so the
test does not compile the library a second time; a from-scratch `pip install .` configures and
builds it the same way in build-pip/."""
import os
import shutil
import subprocess
import sys
import textwrap

import pytest

SOURCE = os.environ["LBMPC_SOURCE_DIR"]
BUILD = os.environ["LBMPC_CMAKE_BUILD_DIR"]


def run(cmd, cwd, env=None, check=True):
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    if check and proc.returncode != 0:
        raise AssertionError(f"{cmd} exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}")
    return proc


@pytest.fixture(scope="module")
def venv(tmp_path_factory):
    root = tmp_path_factory.mktemp("venv")
    run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", str(root)], cwd=root)
    env = dict(os.environ, LBMPC_CMAKE_BUILD_DIR=BUILD, PIP_NO_INDEX="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    env.pop("PYTHONPATH", None)
    run([str(root / "bin" / "pip"), "install", "--no-build-isolation", SOURCE], cwd=root, env=env)
    return root


def clean_env():
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)  # nothing from the build tree
    return env


def test_import_from_anywhere_finds_the_installed_package(venv, tmp_path):
    out = run([str(venv / "bin" / "python"), "-c", "import lbmpc; print(lbmpc.__file__); print(lbmpc.__version__); "
               "print(lbmpc.quadrotor.problem(5).dims.N)"], cwd=tmp_path, env=clean_env()).stdout.split()
    assert out[0].startswith(str(venv)) and "site-packages" in out[0]
    assert out[1] == open(os.path.join(SOURCE, "CMakeLists.txt")).read().split("project(lbmpc VERSION ")[1].split()[0]
    assert out[2] == "5"
    for stub in ("py.typed", "__init__.pyi", os.path.join("_lbmpc", "__init__.pyi"), os.path.join("_lbmpc", "quadrotor.pyi")):
        assert os.path.exists(os.path.join(os.path.dirname(out[0]), stub)), stub


def test_an_example_runs_outside_the_tree(venv, tmp_path):
    example = tmp_path / "first_solve.py"
    shutil.copyfile(os.path.join(SOURCE, "examples", "01_single_solve.py"), example)
    out = run([str(venv / "bin" / "python"), str(example)], cwd=tmp_path, env=clean_env()).stdout
    assert out.count("status solved") == 2, out


def test_the_stubs_reach_a_type_checker(venv, tmp_path):
    good = tmp_path / "good.py"
    good.write_text(textwrap.dedent("""\
        import lbmpc
        problem: lbmpc.Problem = lbmpc.quadrotor.problem(30)
        solver = lbmpc.make_solver(problem, lbmpc.SolverOptions(lbmpc.SolverKind.Auto))
        status: lbmpc.SolveStatus = solver.solve()
        """))
    bad = tmp_path / "bad.py"
    bad.write_text("import lbmpc\nproblem = lbmpc.quadrotor.problem('thirty')\nlbmpc.no_such_name\n")
    mypy = [str(venv / "bin" / "python"), "-m", "mypy", "--no-incremental", "--cache-dir", os.devnull]
    ok = run(mypy + [str(good)], cwd=tmp_path, env=clean_env(), check=False)
    assert ok.returncode == 0, ok.stdout
    ko = run(mypy + [str(bad)], cwd=tmp_path, env=clean_env(), check=False)
    assert ko.returncode == 1, ko.stdout
    assert 'Argument 1 to "problem" has incompatible type "str"' in ko.stdout, ko.stdout
    assert 'has no attribute "no_such_name"' in ko.stdout, ko.stdout
