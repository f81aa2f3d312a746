"""The planner's error for requests it cannot take (its own module: the solver and its parts raise it)."""


class PlanningError(ValueError):
    """A request the planner cannot take (bad side, throw, shape or constraint name)."""
