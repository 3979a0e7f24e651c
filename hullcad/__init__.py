"""hullcad: hull curve networks to four-sided B-spline patches, a sewn shell, IGES and STEP."""

__version__ = "0.1.0"
