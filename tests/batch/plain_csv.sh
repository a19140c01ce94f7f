#!/bin/sh
# ctest "plain_csv": tests/batch/plain_csv.py with Debian's Python, which sees python3-pandas
# (tools/deps.sh installs it). usage: plain_csv.sh EILC SOURCE_DIR
here=$(cd "$(dirname "$0")" && pwd)
if ! /usr/bin/python3 -c 'import pandas' 2>/dev/null; then
  echo "plain_csv: /usr/bin/python3 has no pandas: run tools/deps.sh (python3-pandas)" >&2
  exit 1
fi
exec /usr/bin/python3 "$here/plain_csv.py" "$1" "$2"
