"""Errors a user can act on: each names the file and what is wrong with it."""


class InputError(ValueError):
    """Bad input data (missing, unreadable or inconsistent file)."""

    def __init__(self, path, problem: str):
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}")


class StageError(RuntimeError):
    """A stage ran on valid input but its result is not good enough to go on with."""
