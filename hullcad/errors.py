"""Errors that reach the user as one line: file, line, polycurve and what is wrong."""

from __future__ import annotations


class HullcadError(Exception):
    """Base of every error the command line turns into a one-line message and exit code 2."""


def located(message: str, source: str | None, line: int | None, curve: str | None) -> str:
    """``FILE[:LINE]: [polycurve NAME:] message``, the one-line form of errors and warnings."""
    where = source or "<network>"
    if line is not None:
        where += f":{line}"
    curve_part = f" polycurve {curve}:" if curve else ""
    return f"{where}:{curve_part} {message}"


class ConversionError(HullcadError):
    """A stage of the conversion failed numerically, or its layout is beyond what one
    conversion makes (the network named)."""


class NetworkWarning(UserWarning):
    """Network input that was mended on reading (merged repeated points), as one located line."""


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
        return located(self.message, self.source, self.line, self.curve)
