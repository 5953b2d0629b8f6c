"""Local Hugging Face ``transformers`` checkpoints for the optional learned backends.

Only a folder on disk named in config is ever read (``local_files_only``): nothing is
downloaded, at run time or in tests. A folder that is missing, or that transformers cannot
load, is an :class:`~wrivinder.errors.InputError` naming it."""

import logging
from pathlib import Path

import cv2
import numpy as np

from .errors import InputError

log = logging.getLogger(__name__)

HELP = ("a local transformers checkpoint folder (config.json, model.safetensors or pytorch_model.bin, "
        "preprocessor_config.json), e.g. one written by save_pretrained(); nothing is downloaded")


def checkpoint_folder(path, key: str) -> Path:
    """The checkpoint folder config names under ``key``, checked before transformers sees it."""
    folder = Path(path).expanduser()
    if not folder.is_dir():
        raise InputError(folder, f"{key} names no folder here; it must be {HELP}")
    if not (folder / "config.json").is_file():
        raise InputError(folder, f"no config.json in the folder {key} names; it must be {HELP}")
    return folder


def require_transformers(path, key: str) -> None:
    """The learned backends need the optional ``transformers`` package: say how to get it."""
    try:
        import transformers  # noqa: F401
    except ImportError as err:
        raise InputError(path, f"{key} names weights, but the learned backends' packages are not installed: "
                               "pip install -r requirements-learned.txt (or pip install 'wrivinder[learned]')"
                         ) from err


def load_checkpoint(path, key: str, auto_classes: list):
    """(model in eval mode, image processor) of the first of ``auto_classes`` whose mapping
    knows the checkpoint's model type."""
    folder = checkpoint_folder(path, key)
    from transformers import AutoConfig, AutoImageProcessor
    from transformers.utils import logging as hf_logging

    hf_logging.disable_progress_bar()
    try:
        config = AutoConfig.from_pretrained(folder, local_files_only=True)
    except Exception as err:  # noqa: BLE001  (transformers raises many kinds; all mean "unusable")
        raise InputError(folder, f"{key}: transformers cannot read its config.json "
                                 f"({type(err).__name__}: {err})") from err
    auto = next((cls for cls in auto_classes if type(config) in cls._model_mapping), None)
    if auto is None:
        names = ", ".join(cls.__name__ for cls in auto_classes)
        raise InputError(folder, f"{key}: model type {config.model_type!r} is not one {names} can load")
    try:
        processor = AutoImageProcessor.from_pretrained(folder, local_files_only=True)
    except ImportError as err:
        raise InputError(folder, f"{key}: its image processor needs a package that is not installed "
                                 f"({err}); torchvision is not part of this build") from err
    except Exception as err:  # noqa: BLE001
        raise InputError(folder, f"{key}: no usable preprocessor_config.json ({type(err).__name__}: {err})") from err
    try:
        model, info = auto.from_pretrained(folder, local_files_only=True, output_loading_info=True)
    except Exception as err:  # noqa: BLE001
        raise InputError(folder, f"{key}: the weights cannot be loaded ({type(err).__name__}: {err})") from err
    missing = list(info.get("missing_keys", []))
    total = len(model.state_dict())
    if missing and len(missing) >= 0.5 * total:
        raise InputError(folder, f"{key}: {len(missing)} of {total} weights are missing from the checkpoint "
                                 f"(not a {type(model).__name__} checkpoint?)")
    if missing:
        log.warning("%s: %d of %d weights missing from %s, left at their initial values", key, len(missing), total,
                    folder)
    model.eval()
    log.info("%s: %s from %s", key, type(model).__name__, folder)
    return model, processor


def read_rgb(path, downscale: float) -> np.ndarray:
    """(H, W, 3) uint8 RGB photo, shrunk by ``downscale`` (>= 1)."""
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise InputError(path, "could not read the photo the SfM model names")
    if downscale > 1:
        h, w = bgr.shape[:2]
        bgr = cv2.resize(bgr, (max(1, round(w / downscale)), max(1, round(h / downscale))),
                         interpolation=cv2.INTER_AREA)
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
