"""What the Python tests of tools/ share: `python3 TEST.py EILC_BINARY` runs the module's
unittest cases with EILC (the binary, absolute) and TMP (a temporary folder, removed at the
end) set in the module."""

import os
import sys
import tempfile
import unittest


def main(prefix):
    module = sys.modules["__main__"]
    module.EILC = os.path.abspath(sys.argv.pop(1))
    module.TMP = tempfile.TemporaryDirectory(prefix=prefix)
    try:
        unittest.main(module=module, verbosity=2)
    finally:
        module.TMP.cleanup()
