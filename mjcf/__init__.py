"""MJCF templates (data package): arena, disc robot, obstacle primitives, camera and lights."""

from pathlib import Path

TEMPLATE_DIR = Path(__file__).resolve().parent
