"""Drive train: the epicyclic differential, the belt and the arrangements of the two motors."""

from hymac.drivetrain.arrangement import ARRANGEMENTS, Coupling, coupling
from hymac.drivetrain.differential import Differential

__all__ = ["ARRANGEMENTS", "Coupling", "coupling", "Differential"]
