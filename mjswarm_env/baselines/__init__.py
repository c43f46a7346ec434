"""Classical controllers that need no learning (and no torch)."""
from .hover import HoverController, attitude_thrust_to_commands

__all__ = ["HoverController", "attitude_thrust_to_commands"]
