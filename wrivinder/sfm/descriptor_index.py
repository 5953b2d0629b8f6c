"""COLMAP's CPU SIFT matching, with each photo's descriptor index built once for all its calls.

pycolmap's matcher builds the index of every photo a call involves (a k-means inverted file over
its descriptors: about 70 ms for V2's 5,500) and drops it when the call ends. The grown pairs
take 7 calls on V2, so it built 559 indices where 150 do, and searched every descriptor of both
photos of a pair (benchmarks/README.md, sessions 28 and 30). This matcher keeps each index, and
asks back only for the descriptors matched forward, which is all that COLMAP's cross-check reads.
Otherwise it is COLMAP 4.2's matching, to the match: the same faiss index (an inverted file of
4 sqrt(n) lists holding the descriptors' bytes, 8 lists searched; exact below 512 descriptors),
each descriptor's two nearest, COLMAP's distance and ratio tests, and no matches written for a
pair with fewer than verification needs. The verification is COLMAP's own
(``pycolmap.verify_matches``). On all 1,768 of V2's grown pairs both the raw matches and the
two-view geometries are pycolmap's, to the last (``benchmarks.matcher_identity``;
tests/test_sfm_descriptor_index.py checks it on the tiny scene).
"""

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import faiss
import numpy as np
import pycolmap

SIFT = pycolmap.FeatureMatchingOptions().sift  # COLMAP's ratio, distance and cross-check defaults
SQUARED_DESCRIPTOR_NORM = 512.0 ** 2  # COLMAP's SIFT descriptors are unit vectors times 512, in bytes
MIN_INDEXED_DESCRIPTORS = 512  # from here on an inverted file, below it an exact search (COLMAP's)
LISTS_SEARCHED = 8


def build_index(descriptors: np.ndarray) -> faiss.Index:
    """COLMAP's index over a photo's (N, 128) byte descriptors."""
    data = np.ascontiguousarray(descriptors, np.float32)
    exact = faiss.IndexFlatL2(data.shape[1])
    if len(data) < MIN_INDEXED_DESCRIPTORS:
        exact.add(data)
        return exact
    index = faiss.IndexIVFScalarQuantizer(exact, data.shape[1], int(4 * np.sqrt(len(data))),
                                          faiss.ScalarQuantizer.QT_8bit_direct, faiss.METRIC_L2, False)
    exact.this.disown()  # the index owns its quantizer from here on, and frees it with itself
    index.own_fields = True
    index.cp.min_points_per_centroid = 1
    index.train(data)
    index.add(data)
    return index


def nearest_passing(index: faiss.Index, queries: np.ndarray) -> np.ndarray:
    """For each query descriptor, its nearest in ``index`` where that passes COLMAP's distance
    and ratio tests, else -1."""
    if not len(queries):
        return np.zeros(0, np.int64)
    params = faiss.SearchParametersIVF(nprobe=LISTS_SEARCHED) if isinstance(index, faiss.IndexIVF) else None
    distances, nearest = index.search(np.ascontiguousarray(queries, np.float32), 2, params=params)
    best, second = distances[:, 0], distances[:, 1]
    max_distance = SQUARED_DESCRIPTOR_NORM * SIFT.max_distance ** 2
    passes = (nearest[:, 0] >= 0) & (best <= max_distance) & (np.sqrt(best) < SIFT.max_ratio * np.sqrt(second))
    return np.where(passes, nearest[:, 0], -1)


def mutual_matches(descriptors_a, index_a, descriptors_b, index_b) -> np.ndarray:
    """(M, 2) COLMAP's cross-checked matches (a's descriptor, b's), by a's index ascending."""
    forward = nearest_passing(index_b, descriptors_a)
    found = np.flatnonzero(forward >= 0)
    back = nearest_passing(index_a, descriptors_b[forward[found]])
    kept = back == found
    return np.c_[found[kept], forward[found][kept]].astype(np.uint32)


class IndexMatcher:
    """Matches name pairs into ``database`` as COLMAP does, each photo's index built once."""

    def __init__(self, database, threads: int):
        self.database, self.threads = Path(database), max(1, threads)
        self._descriptors, self._indices = {}, {}

    def _index_photos(self, db, image_ids) -> None:
        """Read and index the photos not indexed yet."""
        for image_id in image_ids:
            if image_id not in self._indices:
                self._descriptors[image_id] = np.asarray(db.read_descriptors(image_id).data)
                self._indices[image_id] = build_index(self._descriptors[image_id])

    def _pair_matches(self, image_ids: tuple[int, int]) -> np.ndarray:
        a, b = image_ids
        return mutual_matches(self._descriptors[a], self._indices[a], self._descriptors[b], self._indices[b])

    def match(self, pairs, pairs_file: Path, verification: pycolmap.TwoViewGeometryOptions) -> None:
        """Match and verify the name pairs not matched yet (as COLMAP, which skips the others);
        ``pairs_file`` is written with them for the verification. The pairs are searched a pair a
        thread (faiss lets go of Python's lock), as one search spread over threads keeps them less
        busy: round 1 of V2's grown pairs in 16 s against 19 s."""
        db = pycolmap.Database.open(str(self.database))
        try:
            ids = {image.name: image.image_id for image in db.read_all_images()}
            pairs = [(a, b) for a, b in pairs if not db.exists_matches(ids[a], ids[b])]
            id_pairs = [(ids[a], ids[b]) for a, b in pairs]
            before = faiss.omp_get_max_threads()
            try:
                faiss.omp_set_num_threads(self.threads)  # faiss's k-means on every thread, one index at a time
                self._index_photos(db, sorted({image_id for pair in id_pairs for image_id in pair}))
                faiss.omp_set_num_threads(1)  # then one thread a pair
                with ThreadPoolExecutor(self.threads) as pool:
                    found = list(pool.map(self._pair_matches, id_pairs))
            finally:
                faiss.omp_set_num_threads(before)
            with pycolmap.DatabaseTransaction(db):
                for (a, b), matches in zip(id_pairs, found):
                    if len(matches) < verification.min_num_inliers:  # COLMAP keeps none of too few to verify
                        matches = np.zeros((0, 2), np.uint32)
                    db.write_matches(a, b, matches)
        finally:
            db.close()
        pairs_file.write_text("".join(f"{a} {b}\n" for a, b in pairs))
        if pairs:
            pycolmap.verify_matches(self.database, pairs_file, verification)
