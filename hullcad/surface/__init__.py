"""Surfaces from the curve network: exact side curves, then patches fitted to them."""
