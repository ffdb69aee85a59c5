"""Make the shared test helpers of test/ (ros_graph_helpers) importable from every package."""

from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parent / 'test'))
