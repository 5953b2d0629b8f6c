"""Structure from motion with pycolmap: features, pair selection, mapping, the largest model."""
