"""Suite-wide set-up: our hypothesis profile (see qhlab.harness.profiles), the repo root on
sys.path so worker processes can import ``tests.fixtures``."""
import sys
from pathlib import Path

from qhlab.harness.profiles import load

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

HYPOTHESIS_PROFILE = load()
