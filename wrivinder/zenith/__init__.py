"""The vertical, the ground, and the top-down (zenith) orthographic view of a reconstruction."""
