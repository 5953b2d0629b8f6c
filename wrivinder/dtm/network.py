"""The Deep Template Matcher's network: a Siamese ResNet-18 trunk (plain torch.nn, width and
depth from config) whose feature maps are compared by masked cosine correlation, mapped to
a predicted IoU. The same correlation scores a pair of crops in training and every
placement on the tile at once in the search."""

import torch
import torch.nn.functional as F
from torch import nn


class BasicBlock(nn.Module):
    def __init__(self, cin: int, cout: int, stride: int):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(cout)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(cout)
        self.down = None
        if stride != 1 or cin != cout:
            self.down = nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))

    def forward(self, x):
        out = F.relu(self.bn1(self.conv1(x)))
        out = self.bn2(self.conv2(out))
        return F.relu(out + (x if self.down is None else self.down(x)))


class Trunk(nn.Module):
    """ResNet-18 up to ``stages`` residual stages (stride 4 x 2^(stages-1)), 1x1 projection."""

    def __init__(self, width: float = 1.0, stages: int = 2, embed_dim: int = 64):
        super().__init__()
        chans = [max(8, int(round(c * width))) for c in (64, 128, 256, 512)]
        self.stem = nn.Sequential(nn.Conv2d(3, chans[0], 7, 2, 3, bias=False), nn.BatchNorm2d(chans[0]),
                                  nn.ReLU(inplace=True), nn.MaxPool2d(3, 2, 1))
        layers, cin = [], chans[0]
        for i in range(stages):
            stride = 1 if i == 0 else 2
            layers.append(nn.Sequential(BasicBlock(cin, chans[i], stride), BasicBlock(chans[i], chans[i], 1)))
            cin = chans[i]
        self.layers = nn.Sequential(*layers)
        self.project = nn.Conv2d(cin, embed_dim, 1)
        self.stride = 4 * 2 ** (stages - 1)

    def forward(self, x):
        # each image normalised on its own: the render and the tile differ in colour response
        mean = x.mean(dim=(2, 3), keepdim=True)
        std = x.std(dim=(2, 3), keepdim=True).clamp_min(1e-3)
        return self.project(self.layers(self.stem((x - mean) / std)))


def masked_cosine(features, kernels, masks) -> torch.Tensor:
    """Cosine of each template's masked feature map with every same-size window of
    ``features``. features: (1, D, H, W) shared or (B, D, H, W) one per template;
    kernels: (B, D, h, w); masks: (B, 1, h, w). Returns (B, H-h+1, W-w+1)."""
    B, D, h, w = kernels.shape
    weighted = kernels * masks
    t_norm = (weighted * kernels).sum(dim=(1, 2, 3)).clamp_min(1e-8).sqrt()
    energy = (features * features).sum(1, keepdim=True)
    if features.shape[0] == 1:
        num = F.conv2d(features, weighted)[0]
        x_norm = F.conv2d(energy, masks)[0]
    else:
        H, W = features.shape[2:]
        num = F.conv2d(features.reshape(1, B * D, H, W), weighted, groups=B)[0]
        x_norm = F.conv2d(energy.reshape(1, B, H, W), masks, groups=B)[0]
    return num / (t_norm[:, None, None] * x_norm.clamp_min(1e-8).sqrt())


class TemplateMatcher(nn.Module):
    """Siamese trunk + IoU head: IoU ~ sigmoid(gain * cosine + bias)."""

    def __init__(self, width: float = 1.0, stages: int = 2, embed_dim: int = 64):
        super().__init__()
        self.trunk = Trunk(width, stages, embed_dim)
        self.gain = nn.Parameter(torch.tensor(8.0))
        self.bias = nn.Parameter(torch.tensor(-4.0))

    @property
    def stride(self) -> int:
        return self.trunk.stride

    def feature_mask(self, mask) -> torch.Tensor:
        """(B, 1, h, w) pixel mask -> the share of each feature cell the render covers."""
        return F.avg_pool2d(mask, self.stride, self.stride)

    def iou_logits(self, template, mask, candidates) -> torch.Tensor:
        """Logit of the IoU for every window of ``candidates`` the size of ``template``."""
        kernels = self.trunk(template)
        return self.gain * masked_cosine(self.trunk(candidates), kernels, self.feature_mask(mask)) + self.bias
