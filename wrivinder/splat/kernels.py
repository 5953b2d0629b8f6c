"""Compiled (numba) kernels of the tile rasterizer: binning, forward and hand-written backward.

Per 16x16 tile, the Gaussians touching it are composited front to back with the rules of
the reference 3DGS rasterizer: alpha = min(0.99, opacity * G), fragments below 1/255 are
skipped, and a pixel stops once its transmittance would fall below 1e-4. The backward pass
walks each pixel's fragments back to front and needs only the final transmittance and the
number of fragments seen, like the CUDA original. Tiles are split into one chunk per thread,
each with its own gradient buffer, so the accumulation has no races and is deterministic."""

import numba as nb
import numpy as np

TILE = 16
ALPHA_MIN = 1.0 / 255.0
ALPHA_MAX = 0.99
T_MIN = 1e-4


@nb.njit(cache=True)
def bin_gaussians(means2d, radii, depths, valid, width, height):
    """Counting sort of (tile, depth): per tile, the ids of the Gaussians that touch it, near first."""
    tiles_x = (width + TILE - 1) // TILE
    tiles_y = (height + TILE - 1) // TILE
    n = means2d.shape[0]
    x0 = np.zeros(n, np.int64)
    x1 = np.zeros(n, np.int64)
    y0 = np.zeros(n, np.int64)
    y1 = np.zeros(n, np.int64)
    counts = np.zeros(tiles_x * tiles_y + 1, np.int64)
    for i in range(n):
        if not valid[i]:
            continue
        r = radii[i]
        x0[i] = max(0, min(tiles_x, int(np.floor((means2d[i, 0] - r) / TILE))))
        x1[i] = max(0, min(tiles_x, int(np.floor((means2d[i, 0] + r) / TILE)) + 1))
        y0[i] = max(0, min(tiles_y, int(np.floor((means2d[i, 1] - r) / TILE))))
        y1[i] = max(0, min(tiles_y, int(np.floor((means2d[i, 1] + r) / TILE)) + 1))
        for ty in range(y0[i], y1[i]):
            for tx in range(x0[i], x1[i]):
                counts[ty * tiles_x + tx + 1] += 1
    offsets = np.cumsum(counts)
    ids = np.empty(offsets[-1], np.int64)
    fill = offsets[:-1].copy()
    for i in np.argsort(depths, kind="mergesort"):
        if not valid[i]:
            continue
        for ty in range(y0[i], y1[i]):
            for tx in range(x0[i], x1[i]):
                t = ty * tiles_x + tx
                ids[fill[t]] = i
                fill[t] += 1
    return ids, offsets


@nb.njit(inline="always")
def _gather(ids, start, end, means2d, conics, opacities, log_cut, features):
    """The tile's Gaussians as one contiguous block (x, y, a, b, c, opacity, cut, f0..f3),
    so the 256 pixels that walk it read memory in order."""
    local = np.empty((end - start, 11), np.float32)
    for k in range(start, end):
        g = ids[k]
        row = local[k - start]
        row[0], row[1] = means2d[g, 0], means2d[g, 1]
        row[2], row[3], row[4] = conics[g, 0], conics[g, 1], conics[g, 2]
        row[5], row[6] = opacities[g], log_cut[g]
        row[7], row[8], row[9], row[10] = features[g, 0], features[g, 1], features[g, 2], features[g, 3]
    return local


@nb.njit(inline="always", fastmath=True)
def _local_fragment(row, px, py):
    """alpha, G, dx, dy of a gathered Gaussian at a pixel; alpha 0 when it cannot reach
    1/255 (the cut, log(ALPHA_MIN / opacity), lets most far fragments skip the exp)."""
    dx = px - row[0]
    dy = py - row[1]
    power = -0.5 * (row[2] * dx * dx + row[4] * dy * dy) - row[3] * dx * dy
    if power > 0.0 or power < row[6]:
        return 0.0, 0.0, dx, dy
    gauss = np.exp(power)
    return min(ALPHA_MAX, row[5] * gauss), gauss, dx, dy


@nb.njit(cache=True)
def alpha_cutoffs(opacities):
    out = np.empty_like(opacities)
    for i in range(opacities.shape[0]):
        out[i] = np.log(ALPHA_MIN / max(opacities[i], 1e-12)) - 1e-4
    return out


@nb.njit(parallel=True, cache=True, fastmath=True)
def forward(ids, offsets, means2d, conics, opacities, features, width, height, n_chunks):
    """features: (N, 4) colour + depth. Returns image (H, W, 4), final T (H, W), fragments seen (H, W)."""
    tiles_x = (width + TILE - 1) // TILE
    n_tiles = offsets.shape[0] - 1
    log_cut = alpha_cutoffs(opacities)
    image = np.zeros((height, width, 4), np.float32)
    final_t = np.ones((height, width), np.float32)
    n_seen = np.zeros((height, width), np.int32)
    for chunk in nb.prange(n_chunks):
        for tile in range(chunk, n_tiles, n_chunks):
            start, end = offsets[tile], offsets[tile + 1]
            local = _gather(ids, start, end, means2d, conics, opacities, log_cut, features)
            tx0 = (tile % tiles_x) * TILE
            ty0 = (tile // tiles_x) * TILE
            for py_i in range(ty0, min(ty0 + TILE, height)):
                for px_i in range(tx0, min(tx0 + TILE, width)):
                    px, py = px_i + 0.5, py_i + 0.5
                    t = 1.0
                    acc0 = acc1 = acc2 = acc3 = 0.0
                    seen = 0
                    for k in range(end - start):
                        row = local[k]
                        alpha, _, _, _ = _local_fragment(row, px, py)
                        if alpha < ALPHA_MIN:
                            continue
                        next_t = t * (1.0 - alpha)
                        if next_t < T_MIN:
                            break
                        w = alpha * t
                        acc0 += row[7] * w
                        acc1 += row[8] * w
                        acc2 += row[9] * w
                        acc3 += row[10] * w
                        t = next_t
                        seen = k + 1
                    image[py_i, px_i, 0] = acc0
                    image[py_i, px_i, 1] = acc1
                    image[py_i, px_i, 2] = acc2
                    image[py_i, px_i, 3] = acc3
                    final_t[py_i, px_i] = t
                    n_seen[py_i, px_i] = seen
    return image, final_t, n_seen


@nb.njit(parallel=True, cache=True, fastmath=True)
def backward(ids, offsets, means2d, conics, opacities, features, final_t, n_seen, grad_image, grad_alpha,
             width, height, n_chunks):
    """Gradients per Gaussian: columns 0-1 mean2d, 2-4 conic (a, b, c), 5 opacity, 6-9 features."""
    tiles_x = (width + TILE - 1) // TILE
    n_tiles = offsets.shape[0] - 1
    n = means2d.shape[0]
    log_cut = alpha_cutoffs(opacities)
    grads = np.zeros((n_chunks, n, 10), np.float32)
    for chunk in nb.prange(n_chunks):
        out = grads[chunk]
        for tile in range(chunk, n_tiles, n_chunks):
            start = offsets[tile]
            local = _gather(ids, start, offsets[tile + 1], means2d, conics, opacities, log_cut, features)
            tx0 = (tile % tiles_x) * TILE
            ty0 = (tile // tiles_x) * TILE
            for py_i in range(ty0, min(ty0 + TILE, height)):
                for px_i in range(tx0, min(tx0 + TILE, width)):
                    px, py = px_i + 0.5, py_i + 0.5
                    t_final = final_t[py_i, px_i]
                    t = t_final
                    # what the fragments behind contribute per unit transmittance, and the last one seen
                    behind0 = behind1 = behind2 = behind3 = 0.0
                    last0 = last1 = last2 = last3 = 0.0
                    last_alpha = 0.0
                    gi0 = grad_image[py_i, px_i, 0]
                    gi1 = grad_image[py_i, px_i, 1]
                    gi2 = grad_image[py_i, px_i, 2]
                    gi3 = grad_image[py_i, px_i, 3]
                    g_a = grad_alpha[py_i, px_i]
                    for k in range(n_seen[py_i, px_i] - 1, -1, -1):
                        row = local[k]
                        g = ids[start + k]
                        alpha, gauss, dx, dy = _local_fragment(row, px, py)
                        if alpha < ALPHA_MIN:
                            continue
                        t = t / (1.0 - alpha)
                        behind0 = last_alpha * last0 + (1.0 - last_alpha) * behind0
                        behind1 = last_alpha * last1 + (1.0 - last_alpha) * behind1
                        behind2 = last_alpha * last2 + (1.0 - last_alpha) * behind2
                        behind3 = last_alpha * last3 + (1.0 - last_alpha) * behind3
                        f0, f1, f2, f3 = row[7], row[8], row[9], row[10]
                        w = alpha * t
                        out[g, 6] += w * gi0
                        out[g, 7] += w * gi1
                        out[g, 8] += w * gi2
                        out[g, 9] += w * gi3
                        d_alpha = ((f0 - behind0) * gi0 + (f1 - behind1) * gi1 + (f2 - behind2) * gi2
                                   + (f3 - behind3) * gi3) * t
                        d_alpha += g_a * t_final / (1.0 - alpha)  # alpha output = 1 - prod(1 - alpha_i)
                        last0, last1, last2, last3 = f0, f1, f2, f3
                        last_alpha = alpha
                        if row[5] * gauss >= ALPHA_MAX:
                            continue  # clamped: no gradient reaches opacity or shape
                        d_power = d_alpha * row[5] * gauss
                        a, b, c = row[2], row[3], row[4]
                        out[g, 0] += d_power * (a * dx + b * dy)
                        out[g, 1] += d_power * (b * dx + c * dy)
                        out[g, 2] += d_power * (-0.5 * dx * dx)
                        out[g, 3] += d_power * (-dx * dy)
                        out[g, 4] += d_power * (-0.5 * dy * dy)
                        out[g, 5] += d_alpha * gauss
    total = np.zeros((n, 10), np.float32)
    for chunk in range(n_chunks):
        total += grads[chunk]
    return total
