"""The segmentation network: a small U-Net in plain torch (no torchvision), its checkpoint and inference.

torch is imported by this module only, on first use of the `net` backend or of training.
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from nlrp_repl.errors import NlrpError

INPUTS = "rgb+height"
"""What the net takes, as its card says."""
HEIGHT_SCALE_M = 0.1
"""The height channel's unit: 10 cm above the table is 1.0."""
WIDTHS = (16, 32, 48, 64)
"""Channels at 1/2, 1/4, 1/8 and 1/16 of the image size (a strided stem halves it first: 4× less work,
and the class scores are upsampled back to full size)."""


def _block(c_in: int, c_out: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(c_in, c_out, 3, padding=1, bias=False),
        nn.BatchNorm2d(c_out),
        nn.ReLU(inplace=True),
        nn.Conv2d(c_out, c_out, 3, padding=1, bias=False),
        nn.BatchNorm2d(c_out),
        nn.ReLU(inplace=True),
    )


class UNet(nn.Module):
    """A strided stem, an encoder of four blocks with max-pooling, a decoder with bilinear upsampling and skips.

    Its input: the colour image, and (in_channels 4) each pixel's height above the table from the depth.
    """

    def __init__(self, n_classes: int, widths: tuple[int, ...] = WIDTHS, in_channels: int = 4) -> None:
        super().__init__()
        self.stem = nn.Sequential(
            nn.Conv2d(in_channels, widths[0], 3, stride=2, padding=1, bias=False),
            nn.BatchNorm2d(widths[0]),
            nn.ReLU(inplace=True),
        )
        self.down = nn.ModuleList()
        c = widths[0]
        for w in widths:
            self.down.append(_block(c, w))
            c = w
        self.up = nn.ModuleList(_block(widths[i + 1] + widths[i], widths[i]) for i in reversed(range(len(widths) - 1)))
        self.head = nn.Conv2d(widths[0], n_classes, 1)

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        """Class scores (N×classes×H×W) for images (N×3×H×W)."""
        x = self.stem(image)
        skips = []
        for i, block in enumerate(self.down):
            x = block(x if i == 0 else nn.functional.max_pool2d(x, 2))
            skips.append(x)
        for block, skip in zip(self.up, reversed(skips[:-1]), strict=True):
            x = nn.functional.interpolate(x, size=skip.shape[-2:], mode="bilinear", align_corners=False)
            x = block(torch.cat([x, skip], dim=1))
        return nn.functional.interpolate(self.head(x), size=image.shape[-2:], mode="bilinear", align_corners=False)


def takes_heights(card: dict[str, Any]) -> bool:
    """Whether a checkpoint's net takes heights beside the colours (cards from before say no inputs: RGB)."""
    return card.get("inputs") == INPUTS


def to_input(rgb: np.ndarray, height: np.ndarray | None = None) -> torch.Tensor:
    """H×W×3 uint8 (or N×H×W×3), and heights [m] H×W (or N×H×W) if the net takes them → N×C×H×W float."""
    x = torch.from_numpy(np.ascontiguousarray(rgb)).float() / 127.5 - 1.0
    if x.ndim == 3:
        x = x[None]
    if height is not None:
        h = torch.from_numpy(np.clip(np.asarray(height, dtype=np.float32) / HEIGHT_SCALE_M, -1.0, 4.0))
        x = torch.cat([x, h.reshape(x.shape[:3])[..., None]], dim=3)
    return x.permute(0, 3, 1, 2).contiguous()


def predict(
    model: UNet, rgb: np.ndarray, height: np.ndarray | None = None, class_weights: list[float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Labels and their probabilities for one image.

    A network trained with class weights w overstates each class c by w_c (small objects came out a
    pixel too fat all round); subtracting log w_c from its scores takes that back out.
    """
    with torch.inference_mode():
        scores = model(to_input(rgb, height))
        if class_weights is not None:
            scores = scores - torch.log(torch.tensor(class_weights, dtype=torch.float32))[None, :, None, None]
        probs = torch.softmax(scores, dim=1)[0]
        best, labels = probs.max(dim=0)
    return labels.numpy().astype(np.int64), best.numpy().astype(np.float64)


def save(model: UNet, card: dict[str, Any], path: Path) -> None:
    """Weights (half precision: the checkpoint stays small) and the card, in one file."""
    state = {k: v.half() if v.is_floating_point() else v for k, v in model.state_dict().items()}
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    torch.save({"card": card, "state": state}, tmp)
    tmp.replace(path)


def load(path: Path) -> tuple[UNet, dict[str, Any]]:
    """A trained model and its card; NlrpError with what to do when there is none."""
    if not path.exists():
        raise NlrpError(
            f"no trained segmenter at {path}: train one with 'nlrp train-segmenter', or use '--perception oracle'"
        )
    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
        card = data["card"]
        model = UNet(len(card["classes"]), tuple(card["widths"]), 4 if takes_heights(card) else 3)
        model.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in data["state"].items()})
    except (RuntimeError, KeyError, TypeError, EOFError, pickle.UnpicklingError) as exc:
        first = str(exc).splitlines()[0][:80] if str(exc) else type(exc).__name__
        raise NlrpError(
            f"{path} is not a segmenter checkpoint for this version ({first}); "
            "train one with 'nlrp train-segmenter', or use '--perception oracle'"
        ) from None
    model.eval()
    return model, card
