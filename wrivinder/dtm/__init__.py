"""Placing the zenith render on the satellite tile: the Deep Template Matcher and its NCC baseline."""
