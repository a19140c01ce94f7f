#!/usr/bin/env bash
# Run a Python test of the scripts in tools/ with the interpreter tools/python.sh picks (one that
# sees numpy, PyYAML and matplotlib: Debian's /usr/bin/python3), or skip (77) when there is none.
# usage: run.sh TEST.py EILC_BINARY
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
py=$("$here/../../tools/python.sh") || { echo "no Python with numpy, yaml and matplotlib: skipped"; exit 77; }
exec "$py" "$here/$1" "$2"
