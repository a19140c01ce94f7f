#!/usr/bin/env bash
# Print the path of a Python 3 that can import numpy, yaml and matplotlib.
# Debian's /usr/bin/python3 is tried first (it sees the python3-* packages that tools/deps.sh
# installs); a python3 earlier on PATH, e.g. from pyenv or a virtualenv, may not.
for py in /usr/bin/python3 python3 python; do
  if command -v "$py" >/dev/null 2>&1 &&
     "$py" -c 'import numpy, yaml, matplotlib' >/dev/null 2>&1; then
    command -v "$py"
    exit 0
  fi
done
echo "tools/python.sh: no Python 3 with numpy, yaml and matplotlib; run tools/deps.sh" >&2
exit 1
