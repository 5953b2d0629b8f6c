"""Settings of a synthetic scene (defaults; config.yaml's synthetic_defaults and each scene override them)."""

from dataclasses import dataclass


@dataclass(frozen=True)
class SyntheticSettings:
    kind: str = "image_density"  # or reconstructed_area
    seed: int = 0
    n_images: int = 80
    image_size: tuple = (1024, 768)
    focal_35mm: float = 28.0
    lat: float = 39.1615
    lon: float = -76.8975
    alt: float = 60.0
    crs: str = "EPSG:3857"  # or UTM, or any EPSG code
    gsd_m: float = 0.3
    tile_m: float = 160.0
    tile_offset_frac: float = 0.2  # the photographed place is this far off the tile centre, at most
    grid_rotation_deg: float = 20.0
    ground_texel_m: float = 0.05
    arc_radii: tuple = (5.0, 7.5, 10.0, 13.0)  # image_density: camera rings around the entrance
    arc_spread_deg: float = 75.0
    walk_inward_deg: float = 55.0  # reconstructed_area: view direction off the walking direction
    supersample: int = 1
    satellite_supersample: int = 2
