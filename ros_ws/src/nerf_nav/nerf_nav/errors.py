"""Domain errors of nerf-nav's cores.

Cores raise subclasses of `NerfNavError`; node callbacks catch exactly these, log
a throttled warning with context and answer with a failure. Any other exception
is a bug and may crash loudly.
"""


class NerfNavError(Exception):
    """Base class of every handled failure in a nerf-nav core."""


class ConfigError(NerfNavError, ValueError):
    """A configuration value is out of range or inconsistent (names the field)."""


class InputError(NerfNavError, ValueError):
    """An input array/message has the wrong shape, type, size or holds NaNs."""


class ScenarioError(NerfNavError):
    """A scenario file is missing, malformed or inconsistent."""


class MapLoadError(NerfNavError):
    """A NeRF map file is missing, corrupt or of an unknown version."""


class OutOfMapError(NerfNavError):
    """A query point or region lies outside the map."""


class PlanningError(NerfNavError):
    """Base of the global/local planners' failures."""


class StartOccupiedError(PlanningError):
    """The start cell is lethal or off the map."""


class GoalOccupiedError(PlanningError):
    """The goal cell is lethal or off the map."""


class NoPathFoundError(PlanningError):
    """No path connects start and goal under the current costmap."""


class SearchBudgetError(NoPathFoundError):
    """A* gave up after its expansion budget: no proof that no path exists."""
