#!/usr/bin/env bash
# A non-editable install passes the test suite: build the wheel (in isolation, from pyproject.toml's
# build requirements), install it into a fresh virtual environment, and run the tests from a folder
# outside the checkout, so that they import the installed package and nothing else of the checkout.
#
#   bash scripts/check_wheel.sh                # the tests without the slow end-to-end runs
#   bash scripts/check_wheel.sh tests/test_cli.py -x   # any pytest arguments instead
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
PY=${PYTHON:-python3}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/vcsampler-wheel.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
echo "[wheel] building the wheel and a fresh venv in $WORK"
"$PY" -m venv "$WORK/venv"
VPY=$WORK/venv/bin/python
"$VPY" -m pip install -q --upgrade pip >/dev/null 2>&1 || true
"$VPY" -m pip wheel -q --no-deps -w "$WORK/dist" "$ROOT"
"$VPY" -m pip install -q "$WORK"/dist/vcsampler-*.whl "pytest>=7"
# the tests and their pytest settings only: no package source beside them
cp -r "$ROOT/tests" "$WORK/tests"
cp "$ROOT/pyproject.toml" "$WORK/pyproject.toml"
cd "$WORK"
where=$("$VPY" -c "import vcsampler, pathlib; print(pathlib.Path(vcsampler.__file__).parent)")
case "$where" in
    "$WORK"/venv/*) echo "[wheel] testing the installed package $where" ;;
    *) echo "[wheel] ERROR: vcsampler imported from $where, not from the fresh venv" >&2; exit 1 ;;
esac
if [ $# -eq 0 ]; then set -- -m "not slow"; fi
# the checkout's mask cache, so that the masks are not generated again
VCSAMPLER_CACHE=${VCSAMPLER_CACHE:-$ROOT/.cache/masks} "$VPY" -m pytest -p no:cacheprovider "$@"
