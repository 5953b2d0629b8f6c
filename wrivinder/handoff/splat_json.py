"""splat.json, written by the splat stage: how well the splats render held-out photos, which the
ortho stage reads to decide whether their depth may hide ground."""

from . import read_record


def held_out_psnr(path) -> float | None:
    """The held-out PSNR in dB, or None where no photo was held out."""
    return read_record(path, "splat").get("held_out", {}).get("psnr")
