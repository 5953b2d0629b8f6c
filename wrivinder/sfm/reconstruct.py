"""The SfM stage: photos -> COLMAP binary models (the largest, and the others big enough to be
geolocated on their own) + report."""

import logging
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pycolmap

from ..errors import StageError
from ..io import atomic_dir, write_json
from ..progress import Progress
from ..scene import check_images
from .features import extract
from .ground_resection import LeafPhoto, pose_left_out
from .left_out_features import match_counts, redetect_left_out
from .matching import MIN_VERIFIED_INLIERS, MatchReport, fewest_partners, match_scene, partner_counts, verified_pairs
from .model import write_ground_posed
from .model_search import ModelSearch
from .settings import SfmSettings
from .submodels import cross_model_pairs, model_image_names, models_to_geolocate, write_submodels
from .top_down import pose_on_top_down
from .upright import upright_folder

log = logging.getLogger(__name__)


def _global_mapping(database, images_dir, out: Path, settings: SfmSettings) -> dict:
    options = pycolmap.GlobalPipelineOptions()
    options.num_threads = settings.threads
    options.random_seed = settings.seed
    return pycolmap.global_mapping(database, images_dir, out, options)


def incremental_options(settings: SfmSettings) -> pycolmap.IncrementalPipelineOptions:
    """pycolmap's incremental pipeline options from the sfm settings (the rest are COLMAP's)."""
    options = pycolmap.IncrementalPipelineOptions()
    options.num_threads = settings.threads
    options.random_seed = settings.seed
    options.mapper.num_threads = settings.threads
    options.mapper.random_seed = settings.seed
    options.mapper.init_min_tri_angle = settings.init_min_tri_angle
    options.mapper.init_max_forward_motion = settings.init_max_forward_motion
    options.mapper.abs_pose_min_num_inliers = settings.abs_pose_min_num_inliers
    options.mapper.ba_global_ignore_redundant_points3D = settings.ba_global_ignore_redundant_points
    options.triangulation.random_seed = settings.seed
    options.triangulation.ignore_two_view_tracks = not settings.two_view_tracks
    return options


def _incremental_mapping(database, images_dir, out: Path, settings: SfmSettings) -> dict:
    """COLMAP's incremental pipeline, its search for more models stopped as ``model_search`` says
    (``sfm.model_search_stops``); each model written to ``out/<id>``."""
    options = incremental_options(settings)
    options.image_path = str(images_dir)  # the points' colours are read from the photos
    manager = pycolmap.ReconstructionManager()
    db = pycolmap.Database.open(str(database))
    try:
        pipeline = pycolmap.IncrementalPipeline(options, db, manager)
        if settings.model_search_stops:
            names = [image.name for image in db.read_all_images()]
            pipeline.add_callback(pycolmap.IncrementalPipelineCallback.INITIAL_IMAGE_PAIR_REG_CALLBACK,
                                  ModelSearch(pipeline.options, manager, names, verified_pairs(database),
                                              settings.min_model_images))
        pipeline.run()
    finally:
        db.close()
    models = {k: manager.get(k) for k in range(manager.size())}
    for k, model in models.items():
        (out / str(k)).mkdir()
        model.write(out / str(k))
    if settings.ba_global_ignore_redundant_points:  # the points left out while growing are refined once, with all
        final = _final_adjustment(settings)
        for model in models.values():
            pycolmap.bundle_adjustment(model, final)
    return models


def _final_adjustment(settings: SfmSettings) -> pycolmap.BundleAdjustmentOptions:
    options = pycolmap.BundleAdjustmentOptions()
    options.print_summary = False
    options.ceres.solver_options.num_threads = settings.threads
    return options


MAPPERS = {"incremental": _incremental_mapping, "global": _global_mapping}  # sfm.mapper -> pycolmap's mapper


def keeps_two_view_tracks(partners: dict[str, int], settings: SfmSettings) -> bool:
    """Whether the mapper triangulates points seen by two photos only (``partners``: each photo's
    verified partners). When asked for (``sfm.two_view_tracks``), they are dropped only from a
    scene of ``sfm.two_view_tracks_dropped_from_images`` photos on, where every photo with a
    verified pair has at least ``sfm.two_view_tracks_below_partners``: no pose needs them there,
    and they slow a large scene's mapping. A photo with no verified pair cannot register either
    way and does not count."""
    weakest = fewest_partners(partners)
    return settings.two_view_tracks and (len(partners) < settings.two_view_tracks_dropped_from_images
                                         or 0 < weakest < settings.two_view_tracks_below_partners)


def map_models(database, images_dir, work: Path, settings: SfmSettings) -> dict:
    """Every model the mapper finds (id -> Reconstruction), written under ``work/models``."""
    if settings.mapper not in MAPPERS:
        raise ValueError(f"sfm.mapper must be one of {tuple(MAPPERS)}, got {settings.mapper!r}")
    out = work / "models"
    out.mkdir()
    return MAPPERS[settings.mapper](database, images_dir, out, settings)


def model_summary(rec: pycolmap.Reconstruction) -> dict:
    return {"images_registered": rec.num_reg_images(), "points": rec.num_points3D(),
            "mean_track_length": rec.compute_mean_track_length(),
            "mean_observations_per_image": rec.compute_mean_observations_per_reg_image(),
            "mean_reprojection_error_px": rec.compute_mean_reprojection_error()}


@dataclass
class SfmRun:
    """What one reconstruction found: every model (largest first) and how it got there."""
    names: list[str]
    models: list[pycolmap.Reconstruction]
    cameras: list[dict]
    matching: MatchReport
    verified_pairs: int
    two_view_tracks: bool  # whether the mapper kept points seen by two photos only (``keeps_two_view_tracks``)
    cross_pairs: list[dict]  # verified photo pairs across models (``models.cross_model_pairs``)
    leaves: list[LeafPhoto]  # photos posed on the ground after the mapping (``ground_resection``)
    turned: list[str]  # photos turned upright from their EXIF orientation
    seconds: dict
    colmap_images: Path  # the folder the database's photos are read from (in ``work``)


@dataclass
class MatchedPhotos:
    """A scene's photos extracted and matched into ``database``: what the mapping starts from."""
    images_dir: Path  # the photos as given
    colmap_images: Path  # the folder the database's photos are read from (upright copies where turned)
    database: Path
    names: list[str]
    cameras: list[dict]
    turned: list[str]
    matching: MatchReport
    verified: set  # name pairs that passed verification
    seconds: dict


def match_photos(images_dir, work: Path, settings: SfmSettings) -> MatchedPhotos:
    """Features, pairs and matches into ``work/database.db``."""
    images_dir, work = Path(images_dir), Path(work)
    pycolmap.set_random_seed(settings.seed)
    rng = np.random.default_rng(settings.seed)
    names = check_images(images_dir, settings.min_images)
    seconds = {}
    database = work / "database.db"
    t = time.perf_counter()
    colmap_images, turned = upright_folder(images_dir, names, work / "upright")
    with Progress(f"sfm features of {len(names)} photos"):
        cameras = extract(database, colmap_images, names, settings.camera_model, settings.max_image_size,
                          settings.max_num_features, settings.threads, settings.affine_shape)
    seconds["features"] = time.perf_counter() - t
    log.info("features: %d photos, %d camera group(s) in %.1f s", len(names), len(cameras), seconds["features"])

    t = time.perf_counter()
    with Progress(f"sfm matching of {len(names)} photos"):
        matching = match_scene(names, database, work, settings, rng)
    verified = verified_pairs(database)  # the database's own count includes the pairs that failed
    seconds["matching"] = time.perf_counter() - t
    log.info("matching: %d pairs (%s, %d round(s)), %d verified in %.1f s", matching.pairs, matching.method,
             matching.rounds, len(verified), seconds["matching"])
    return MatchedPhotos(images_dir, colmap_images, database, names, cameras, turned, matching, verified, seconds)


def map_and_pose(matched: MatchedPhotos, work: Path, settings: SfmSettings) -> SfmRun:
    """Mapping of the matched photos in ``work`` (which holds their database), then the left-out
    photos posed on the ground; raises when no model."""
    names, database, seconds = matched.names, matched.database, dict(matched.seconds)
    partners = partner_counts(matched.verified, names)
    mapping = replace(settings, two_view_tracks=keeps_two_view_tracks(partners, settings))
    log.info("mapping with%s points seen by two photos only (fewest verified partners of a matched photo: %s)",
             "" if mapping.two_view_tracks else "out", fewest_partners(partners))
    t = time.perf_counter()
    with Progress(f"sfm mapping ({settings.mapper})"):
        models = sorted(map_models(database, matched.colmap_images, work, mapping).values(),
                        key=lambda m: -m.num_reg_images())
    seconds["mapping"] = time.perf_counter() - t
    if not models:
        raise StageError(f"{matched.images_dir}: SfM found no model (no initial image pair with enough "
                         f"overlap among {len(names)} photos)")
    log.info("mapping: %d model(s) %s in %.1f s", len(models), [m.num_reg_images() for m in models],
             seconds["mapping"])
    leaves = []
    if settings.ground_resection:
        t = time.perf_counter()
        leaves = pose_left_out(models, database, MIN_VERIFIED_INLIERS, settings.abs_pose_min_num_inliers,
                               settings.ground_resection_rounds, settings.seed)
        seconds["ground_resection"] = time.perf_counter() - t
        log.info("ground resection: %d left-out photo(s) posed on their neighbours' ground in %.1f s",
                 len(leaves), seconds["ground_resection"])
        if settings.left_out_redetect:
            leaves += pose_redetected(models, database, matched.colmap_images, names, work, settings, seconds,
                                       [leaf.image for leaf in leaves])
        if settings.top_down_views:
            leaves += pose_top_down(models, database, matched.colmap_images, names, settings, seconds)
    cross = cross_model_pairs(database, models)
    return SfmRun(names, models, matched.cameras, matched.matching, len(matched.verified), mapping.two_view_tracks,
                  cross, leaves, matched.turned, seconds, matched.colmap_images)


def reconstruct(images_dir, work: Path, settings: SfmSettings) -> SfmRun:
    """Features, pairs, matches and mapping in the scratch folder ``work``; raises when no model."""
    return map_and_pose(match_photos(images_dir, work, settings), Path(work), settings)


def pose_redetected(models, database, images_dir, names, work, settings, seconds, posed_before) -> list[LeafPhoto]:
    """The photos no model holds yet, extracted again with denser features, matched and posed on
    the ground again (``left_out_features``); ``posed_before``: the names the first pass posed."""
    registered = set().union(*(set(model_image_names(model)) for model in models))
    left_out = [name for name in names if name not in registered]
    if not left_out:
        return []
    t = time.perf_counter()
    pairs = redetect_left_out(database, images_dir, names, left_out, sorted(registered), work, settings)
    for model in models:  # a model holding a left-out photo unregistered holds its old keypoints
        if any(model.find_image_with_name(name) is not None for name in left_out):
            model.tear_down()
    leaves = [replace(leaf, redetected=True) for leaf in pose_left_out(
        models, database, MIN_VERIFIED_INLIERS, settings.abs_pose_min_num_inliers,
        settings.ground_resection_rounds, settings.seed, posed_before)]
    seconds["left_out_redetect"] = time.perf_counter() - t
    log.info("left-out photos: %d extracted again with denser features, %d pairs matched, %d posed in %.1f s",
             len(left_out), pairs, len(leaves), seconds["left_out_redetect"])
    return leaves


def pose_top_down(models, database, images_dir, names, settings, seconds) -> list[LeafPhoto]:
    """The photos no model holds yet, posed on top-down views of their neighbours' ground (``top_down``)."""
    t = time.perf_counter()
    leaves = pose_on_top_down(models, database, images_dir, names, match_counts(database), settings, settings.seed)
    seconds["top_down_views"] = time.perf_counter() - t
    log.info("top-down views of the ground: %d left-out photo(s) posed in %.1f s", len(leaves),
             seconds["top_down_views"])
    return leaves


def run_sfm(images_dir, sparse_out, report_out, settings: SfmSettings, submodels_out=None) -> dict:
    """Reconstruct; write the largest model to ``sparse_out``, the others of at least
    ``settings.min_model_images`` photos to ``submodels_out/<index>``, the report to ``report_out``."""
    images_dir, sparse_out = Path(images_dir), Path(sparse_out)
    sparse_out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=".sfm-", dir=sparse_out.parent) as work_dir:
        run = reconstruct(images_dir, Path(work_dir), settings)
        best, names = run.models[0], run.names
        summary = model_summary(best)
        fraction = summary["images_registered"] / len(names)
        log.info("largest model registers %d/%d, %d points, %.3f px", summary["images_registered"], len(names),
                 summary["points"], summary["mean_reprojection_error_px"])
        geolocated = models_to_geolocate(run.models, settings.min_model_images) if submodels_out else [0]
        in_geolocated = len({name for k in geolocated for name in model_image_names(run.models[k])})
        if in_geolocated / len(names) < settings.min_registered_fraction:
            raise StageError(f"{images_dir}: SfM registered only {in_geolocated} of {len(names)} photos "
                             f"({in_geolocated / len(names):.0%}) in models of at least {settings.min_model_images} "
                             f"(largest {summary['images_registered']}); sfm.min_registered_fraction is "
                             f"{settings.min_registered_fraction:.0%}. Photos need more overlap.")
        posed_in = {k: [leaf.image for leaf in run.leaves if leaf.model == k] for k in range(len(run.models))}
        with atomic_dir(sparse_out) as tmp:
            best.write(tmp)
            write_ground_posed(tmp, posed_in[0])
        if submodels_out:
            write_submodels(run.models, geolocated, submodels_out, posed_in)
    models = [{"model": k, "images": model_image_names(rec), "images_registered": rec.num_reg_images(),
               "geolocated": k in geolocated} for k, rec in enumerate(run.models)]
    if len(geolocated) > 1:
        log.info("%d more model(s) geolocated on their own: %s photos; %d of %d photos in geolocated models",
                 len(geolocated) - 1, [models[k]["images_registered"] for k in geolocated[1:]], in_geolocated,
                 len(names))
    report = {"images_given": len(names), **summary, "registered_fraction": fraction,
              "unregistered": sorted(set(names) - {best.image(i).name for i in best.reg_image_ids()}),
              "models_found": [m.num_reg_images() for m in run.models], "models": models,
              "min_model_images": settings.min_model_images,
              "images_in_geolocated_models": in_geolocated, "cross_model_pairs": run.cross_pairs,
              "ground_posed": [leaf.as_dict() for leaf in run.leaves],
              "pairs": run.matching.pairs, "pair_selection": run.matching.method,
              "pair_rounds": run.matching.rounds, "prepass_pairs": run.matching.prepass_pairs,
              "prepass_verified": run.matching.prepass_verified, "verified_pairs": run.verified_pairs,
              "two_view_tracks": run.two_view_tracks,
              "cameras": run.cameras, "exif_turned": run.turned, "mapper": settings.mapper, "seconds": run.seconds,
              "seconds_total": sum(run.seconds.values())}
    write_json(report_out, report)
    return report
