# The two README commands.  Each does its own setup (scripts/setup.sh: .venv, pip install -e .[test] and .[denoise],
# Debian's libllvm19 when Dr.Jit's libLLVM is missing or older than 17).
PY := .venv/bin/python
OUT ?= out

.PHONY: demo test lint setup bench wheel-check clean

demo: setup
	$(PY) -m vcsampler mask --size 128 --sigma 1.5 --seed 0 -o $(OUT)/mask.exr --plot
	$(PY) -m vcsampler eval --quick -o $(OUT)/eval

test: setup lint
	$(PY) -m pytest

lint: setup
	$(PY) -m ruff check .

setup:
	@bash scripts/setup.sh

# a non-editable install (built wheel, fresh venv) passes the tests (without the slow ones)
wheel-check:
	bash scripts/check_wheel.sh

bench: setup
	$(PY) eval/bench_mask.py

clean:
	rm -rf $(OUT) .cache
