"""Commands that talk to a board or the simulator: info, render, stream, capture, stats."""
from __future__ import annotations
