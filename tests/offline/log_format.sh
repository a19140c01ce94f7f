#!/bin/sh
# ctest "offline_log_format": tests/offline/log_format.py with Debian's Python (numpy, PyYAML,
# SciPy: tools/deps.sh). usage: log_format.sh EILC
here=$(cd "$(dirname "$0")" && pwd)
if ! /usr/bin/python3 -c 'import numpy, yaml, scipy' 2>/dev/null; then
  echo "offline_log_format: /usr/bin/python3 lacks numpy, PyYAML or SciPy: run tools/deps.sh" >&2
  exit 1
fi
exec /usr/bin/python3 "$here/log_format.py" "$1" "$here/../.."
