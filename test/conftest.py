"""Makes test/'s shared helper modules (ros_domains) importable from every sub-folder."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
