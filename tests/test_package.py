import subprocess
import sys

import dualcarry
from dualcarry import _core


def test_extension_and_package_agree_on_version():
    assert _core.__version__ == dualcarry.__version__


def test_cli_version():
    out = subprocess.run([sys.executable, "-m", "dualcarry", "--version"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert dualcarry.__version__ in out.stdout
