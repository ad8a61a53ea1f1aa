#!/usr/bin/env bash
# Re-make requirements.lock: the exact versions of every package that `pip install -e ".[test]"` resolves in a
# clean venv today (the runtime dependencies of pyproject.toml, the test tools, and all their dependencies).
# Run after changing a dependency in pyproject.toml; tests/test_workflow_conventions.py checks that the lock
# covers every dependency. Usage: bash .ci/update-lock.sh [python]   (default python3; the lock is for its version)
set -euo pipefail
cd "$(dirname "$0")/.."
py="${1:-python3}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$py" -m venv "$tmp/venv"
"$tmp/venv/bin/pip" install -q -e ".[test]"
{
  echo "# Pinned environment of the reproduction (and of the tests): made by .ci/update-lock.sh with"
  echo "# $("$tmp/venv/bin/python" --version) on $(uname -s) $(uname -m); install with"
  echo "#   pip install -r requirements.lock -e .          (README: reproduction and tests)"
  # --all: setuptools too (osqp, a dependency of cvxpy, requires it at run time); pip itself is not pinned
  "$tmp/venv/bin/pip" freeze --exclude-editable --all | grep -v -E '^(pip|wheel)=='
} > requirements.lock
echo "wrote requirements.lock ($(grep -c '==' requirements.lock) pins)"
