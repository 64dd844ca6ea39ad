#!/usr/bin/env bash
# The accuracy sweep: errors of every sampler, sample count, light-sample
# count and light strategy against a converged reference, with their render
# times; bench/accuracy.py says what it runs and writes (--help), and
# bench/accuracy_plot.py draws the charts. FLIP is optional: NVIDIA's
# flip-evaluator is installed from PyPI into bench/.venv-flip the first
# time; when that fails, or with --no-flip, the sweep runs without it.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
exec python3 "$here/accuracy.py" "$@"
