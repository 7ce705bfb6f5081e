"""Prioritised space-time A*: the planner (planner.py), its reservation table (reservation.py), one
robot's space-time search (search.py), and smoothing / fallback of the team's plan (smoothing.py)."""

from .planner import PrioritizedAStarPlanner
from .reservation import Grid, ReservationTable

__all__ = ["Grid", "PrioritizedAStarPlanner", "ReservationTable"]
