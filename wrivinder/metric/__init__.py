"""Metric scale of a reconstruction and the satellite-pixel footprint of its zenith view."""
