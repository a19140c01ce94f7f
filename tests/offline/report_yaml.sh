#!/bin/sh
# ctest "offline_report_yaml": tests/offline/report_yaml.py with a Python that has PyYAML.
# usage: report_yaml.sh EILC
here=$(cd "$(dirname "$0")" && pwd)
py=$("$here/../../tools/python.sh") || exit 1
exec "$py" "$here/report_yaml.py" "$1" "$here/msd.yaml"
