#!/usr/bin/env bash
# Creates .venv with Python 3.12 when it is missing and installs this project into it
# (editable, with the test extra). Re-running is cheap: the install is skipped while
# pyproject.toml is unchanged since the last successful install.
set -euo pipefail
cd "$(dirname "$0")/.."

find_python312() {
    for candidate in python3.12 "$(command -v pyenv >/dev/null 2>&1 && pyenv root)/versions/3.12"*/bin/python3.12; do
        if [ -n "$candidate" ] && command -v "$candidate" >/dev/null 2>&1 \
            && "$candidate" -c 'import sys; assert sys.version_info[:2] == (3, 12)' 2>/dev/null; then
            command -v "$candidate"
            return 0
        fi
    done
    return 1
}

if [ ! -x .venv/bin/python ]; then
    PY=$(find_python312) || { echo "setup: Python 3.12 not found (need python3.12 on PATH or under pyenv)" >&2; exit 1; }
    echo "setup: creating .venv with $PY"
    "$PY" -m venv .venv
    .venv/bin/python -m pip install --quiet --upgrade pip
fi

stamp=.venv/.hdpl-installed
want=$(sha256sum pyproject.toml | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ] || ! .venv/bin/python -c 'import lerobot_hdpl' 2>/dev/null; then
    echo "setup: installing lerobot-hdpl and its dependencies into .venv (first time: a few minutes)"
    .venv/bin/python -m pip install --quiet -e '.[test]'
    echo "$want" > "$stamp"
fi
