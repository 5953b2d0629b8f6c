"""When the incremental mapper stops starting new models.

After the models it has grown, COLMAP starts new ones from the photos still left out until no
initial pair remains, then relaxes its thresholds and starts more. Most of those models hold a
few photos and are discarded as too small: on V2, 14 attempts of 3 photos after the 126-photo
model, about 7 s of a 26-34 s mapping (benchmarks/README.md, session 27). A model is geolocated
on its own from ``min_model_images`` photos, and what a new one adds are photos no model holds
yet: the photos it re-registers from other models are placed already. Photos left out make up
such a model where they hold each other by verified pairs, as the parts of a split walk do. So
once the photos outside the models kept so far hold no linked group of ``min_model_images``, no
further model is started (the attempt under way still ends as COLMAP ends it), and the photos
left out go to the left-out passes (``ground_resection``). A new model could in principle
gather more of them through photos it re-registers; on V2, V1 and a split walk of V2 the rule
left every model COLMAP keeps as it was."""

import numpy as np
import pycolmap
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components


def largest_linked_group(names, pairs) -> int:
    """The most photos of ``names`` that ``pairs`` (name pairs) link to each other through
    photos of ``names`` alone; 0 for no photo."""
    index = {name: k for k, name in enumerate(names)}
    if not index:
        return 0
    links = np.array([(index[a], index[b]) for a, b in pairs if a in index and b in index], np.int64).reshape(-1, 2)
    graph = coo_matrix((np.ones(len(links)), (links[:, 0], links[:, 1])), shape=(len(index), len(index)))
    return int(np.bincount(connected_components(graph, directed=False)[1]).max())


class ModelSearch:
    """Called as each new model starts (COLMAP's initial-pair callback): where the photos outside
    the models kept so far hold no linked group of ``min_images``, it caps the models at those
    kept, so that the mapper stops once the model under way is kept or discarded."""

    def __init__(self, options: pycolmap.IncrementalPipelineOptions, manager: pycolmap.ReconstructionManager,
                 names, verified_pairs, min_images: int):
        self.options, self.manager, self.names = options, manager, list(names)
        self.verified_pairs, self.min_images = list(verified_pairs), min_images
        self.stopped = False

    def __call__(self) -> None:
        kept = [self.manager.get(k) for k in range(self.manager.size() - 1)]  # the last is the one under way
        held = {rec.image(i).name for rec in kept for i in rec.reg_image_ids()}
        outside = [name for name in self.names if name not in held]
        if kept and largest_linked_group(outside, self.verified_pairs) < self.min_images:
            self.options.max_num_models = len(kept)
            self.stopped = True
