"""Errors that reach the user as one line: file, line, polycurve and what is wrong."""

from __future__ import annotations


class HullcadError(Exception):
    """Base of every error the command line turns into a one-line message and exit code 2."""


class NetworkError(HullcadError, ValueError):
    """Bad network input, located by file, line and polycurve where they are known."""

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        line: int | None = None,
        curve: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.source = source
        self.line = line
        self.curve = curve

    def located(self, source: str) -> NetworkError:
        """The same error, naming ``source`` when it named no file yet."""
        if self.source is not None:
            return self
        return NetworkError(self.message, source=source, line=self.line, curve=self.curve)

    def __str__(self) -> str:
        where = self.source or "<network>"
        if self.line is not None:
            where += f":{self.line}"
        curve = f" polycurve {self.curve}:" if self.curve else ""
        return f"{where}:{curve} {self.message}"
