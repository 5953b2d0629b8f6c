"""Synthetic MC-Sat-style scenes with exact ground truth, ray-cast with open3d."""
