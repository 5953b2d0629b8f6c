import numpy as np
import torch
import torch.nn.functional as F

from wrivinder.dtm.network import TemplateMatcher, Trunk, masked_cosine


def test_trunk_strides_and_width():
    torch.manual_seed(0)
    for stages, stride in ((1, 4), (2, 8), (3, 16)):
        trunk = Trunk(width=0.25, stages=stages, embed_dim=16)
        assert trunk(torch.rand(2, 3, 64, 96)).shape == (2, 16, 64 // stride, 96 // stride)
        assert trunk.stride == stride


def test_dense_masked_cosine_equals_the_cosine_of_each_window():
    torch.manual_seed(1)
    features = torch.randn(1, 8, 12, 15)
    kernels, masks = torch.randn(3, 8, 4, 5), torch.rand(3, 1, 4, 5)
    dense = masked_cosine(features, kernels, masks)
    assert dense.shape == (3, 9, 11)
    for b, (y, x) in [(0, (0, 0)), (1, (5, 7)), (2, (8, 10))]:
        window = features[0, :, y:y + 4, x:x + 5]
        m = masks[b, 0]
        cos = (m * (window * kernels[b]).sum(0)).sum() / torch.sqrt(
            (m * (kernels[b] ** 2).sum(0)).sum() * (m * (window ** 2).sum(0)).sum())
        assert torch.isclose(dense[b, y, x], cos, atol=1e-5)
    # one feature map per template gives the same as the shared map
    batched = masked_cosine(features.expand(3, -1, -1, -1), kernels, masks)
    assert torch.allclose(batched, dense, atol=1e-5)


def test_iou_head_trains_on_its_loss():
    torch.manual_seed(2)
    model = TemplateMatcher(width=0.125, stages=2, embed_dim=8)
    template, mask, region = torch.rand(2, 3, 32, 32), torch.ones(2, 1, 32, 32), torch.rand(2, 3, 64, 64)
    target = torch.rand(2, 5, 5)
    optimiser = torch.optim.Adam(model.parameters(), lr=1e-2)
    losses = []
    for _ in range(20):
        loss = F.binary_cross_entropy_with_logits(model.iou_logits(template, mask, region), target)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        losses.append(float(loss.detach()))
    assert losses[-1] < losses[0] - 0.02
    assert np.isfinite(losses).all()
