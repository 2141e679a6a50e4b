#!/usr/bin/env python3
"""Writes the type stubs of the Python package (python/lbmpc/*.pyi) from the built module, with
mypy's stubgen (Debian's python3-mypy), so that editors complete and check `import lbmpc`.

    PYTHONPATH=build/python /usr/bin/python3 scripts/make_stubs.py [--check] [--out DIR]

--check compares with the committed stubs instead of writing them (the test suite runs it: a
binding changed without its stubs fails). The extension's `quadrotor` submodule is not importable
by name, so it is registered in sys.modules first; the extension's stub is then a stub package
(lbmpc/_lbmpc/__init__.pyi, lbmpc/_lbmpc/quadrotor.pyi).
"""
import argparse
import filecmp
import os
import re
import shutil
import sys
import tempfile

from mypy import stubgen

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE = os.path.join(HERE, "..", "python", "lbmpc")
STUBS = ["__init__.pyi", os.path.join("_lbmpc", "__init__.pyi"), os.path.join("_lbmpc", "quadrotor.pyi")]


def generate(out):
    import lbmpc._lbmpc as ext

    sys.modules["lbmpc._lbmpc.quadrotor"] = ext.quadrotor
    # with the submodule, stubgen writes the extension as a stub package: _lbmpc/__init__.pyi
    stubgen.main(["--quiet", "-p", "lbmpc", "-m", "lbmpc._lbmpc.quadrotor", "-o", out])
    root = os.path.join(out, "lbmpc")
    # pybind11 spells Eigen shapes as numpy.float64[m,n], which is no Python type: keep the array
    # type (numpy.ndarray) and drop the shape, so that mypy and editors accept the stubs.
    for s in STUBS:
        path = os.path.join(root, s)
        text = open(path).read()
        text = re.sub(r"numpy\.ndarray\[numpy\.\w+(\[[^\]]*\])?\]", "numpy.ndarray", text)
        open(path, "w").write(text)
    return root


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="compare with python/lbmpc instead of writing")
    ap.add_argument("--out", default=PACKAGE, help="package directory to write the stubs into")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = generate(tmp)
        if args.check:
            stale = [s for s in STUBS if not os.path.exists(os.path.join(PACKAGE, s))
                     or not filecmp.cmp(os.path.join(root, s), os.path.join(PACKAGE, s), shallow=False)]
            if stale:
                print("stale type stubs (rerun scripts/make_stubs.py): " + ", ".join(stale), file=sys.stderr)
                return 1
            print("type stubs up to date")
            return 0
        for s in STUBS:
            os.makedirs(os.path.dirname(os.path.join(args.out, s)), exist_ok=True)
            shutil.copyfile(os.path.join(root, s), os.path.join(args.out, s))
            print("wrote " + os.path.join(args.out, s))
    return 0


if __name__ == "__main__":
    sys.exit(main())
