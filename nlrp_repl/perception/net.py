"""The segmentation network in torch (training only): a small U-Net (no torchvision), its checkpoint, its export.

nlrp itself runs the exported ONNX file with OpenCV (see `runtime`); torch is the optional extra `train`,
imported by this module and `train` only.  `python -m nlrp_repl.perception.net [CHECKPOINT]` exports the
ONNX file and its card beside a checkpoint (default: the shipped one).
"""

from __future__ import annotations

import pickle
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from nlrp_repl.errors import NlrpError
from nlrp_repl.perception import runtime
from nlrp_repl.perception.runtime import INPUTS, takes_heights

__all__ = ["FINE", "INPUTS", "WIDTHS", "UNet", "export_onnx", "load", "predict", "save", "takes_heights", "to_input"]

ONNX_OPSET = 17
"""The ONNX operator set the export targets (OpenCV's DNN module reads it)."""
WIDTHS = (16, 32, 48, 64)
"""Channels at 1/2, 1/4, 1/8 and 1/16 of the image size (a strided stem halves it first: 4× less work)."""
FINE = 8
"""Channels of the full-size stage: the half-size features, upsampled, meet features of the image itself
before the class scores.  Without it (0, the nets before 2026-12-17) the scores were upsampled from half
size, and a small object's outline could not be drawn: a perfect half-size mask of the teddy bear
(~100 pixels from the bird's-eye camera), upsampled, has an IoU of 0.875."""


def _block(c_in: int, c_out: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(c_in, c_out, 3, padding=1, bias=False),
        nn.BatchNorm2d(c_out),
        nn.ReLU(inplace=True),
        nn.Conv2d(c_out, c_out, 3, padding=1, bias=False),
        nn.BatchNorm2d(c_out),
        nn.ReLU(inplace=True),
    )


def _conv(c_in: int, c_out: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(c_in, c_out, 3, stride=stride, padding=1, bias=False), nn.BatchNorm2d(c_out), nn.ReLU(inplace=True)
    )


class UNet(nn.Module):
    """A small U-Net: a strided stem, four encoder blocks, a decoder with skips, and a full-size stage.

    The encoder max-pools, the decoder upsamples bilinearly; the full-size stage (fine > 0) draws the outlines.
    Its input: the colour image, and (in_channels 4) each pixel's height above the table from the depth.
    """

    def __init__(
        self, n_classes: int, widths: tuple[int, ...] = WIDTHS, in_channels: int = 4, fine: int = FINE
    ) -> None:
        super().__init__()
        self.stem = _conv(in_channels, widths[0], stride=2)
        self.down = nn.ModuleList()
        c = widths[0]
        for w in widths:
            self.down.append(_block(c, w))
            c = w
        self.up = nn.ModuleList(_block(widths[i + 1] + widths[i], widths[i]) for i in reversed(range(len(widths) - 1)))
        self.fine = _conv(in_channels, fine) if fine else None
        self.refine = _conv(widths[0] + fine, fine) if fine else None
        self.head = nn.Conv2d(fine or widths[0], n_classes, 1)

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        """Class scores (N×classes×H×W) for images (N×C×H×W)."""
        x = self.stem(image)
        skips = []
        for i, block in enumerate(self.down):
            x = block(x if i == 0 else nn.functional.max_pool2d(x, 2))
            skips.append(x)
        for block, skip in zip(self.up, reversed(skips[:-1]), strict=True):
            x = nn.functional.interpolate(x, size=skip.shape[-2:], mode="bilinear", align_corners=False)
            x = block(torch.cat([x, skip], dim=1))
        if self.fine is None or self.refine is None:
            return nn.functional.interpolate(self.head(x), size=image.shape[-2:], mode="bilinear", align_corners=False)
        x = nn.functional.interpolate(x, size=image.shape[-2:], mode="bilinear", align_corners=False)
        return self.head(self.refine(torch.cat([x, self.fine(image)], dim=1)))


def to_input(rgb: np.ndarray, height: np.ndarray | None = None) -> torch.Tensor:
    """H×W×3 uint8 (or N×H×W×3), and heights [m] H×W (or N×H×W) if the net takes them → N×C×H×W float.

    The same numbers as the ONNX runtime's input (`runtime.to_input`).
    """
    return torch.from_numpy(runtime.to_input(rgb, height))


def scores(model: UNet, rgb: np.ndarray, height: np.ndarray | None = None) -> np.ndarray:
    """Class scores (C×H×W) for one image, in torch."""
    with torch.inference_mode():
        return np.asarray(model(to_input(rgb, height))[0].numpy())


def predict(
    model: UNet, rgb: np.ndarray, height: np.ndarray | None = None, class_weights: list[float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Labels and their probabilities for one image, in torch, after the prior correction (`runtime.best_of`)."""
    return runtime.best_of(scores(model, rgb, height), class_weights)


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
        model = UNet(len(card["classes"]), tuple(card["widths"]), 4 if takes_heights(card) else 3, card.get("fine", 0))
        model.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in data["state"].items()})
    except (RuntimeError, KeyError, TypeError, EOFError, pickle.UnpicklingError) as exc:
        first = str(exc).splitlines()[0][:80] if str(exc) else type(exc).__name__
        raise NlrpError(
            f"{path} is not a segmenter checkpoint for this version ({first}); "
            "train one with 'nlrp train-segmenter', or use '--perception oracle'"
        ) from None
    model.eval()
    return model, card


def export_onnx(model: UNet, card: dict[str, Any], path: Path) -> Path:
    """The model as an ONNX file at path (any image size; float32) and its card beside it (.json).

    Needs the `onnx` package (the `train` extra).  The TorchScript exporter (dynamo=False) gives a plain
    graph OpenCV's DNN module reads; its deprecation warning is not for this use.
    """
    model.eval()
    channels = 4 if takes_heights(card) else 3
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".onnx.tmp")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(
            model,
            (torch.zeros(1, channels, 240, 320),),
            str(tmp),
            dynamo=False,
            opset_version=ONNX_OPSET,
            input_names=["image"],
            output_names=["scores"],
            dynamic_axes={name: {0: "batch", 2: "rows", 3: "columns"} for name in ("image", "scores")},
        )
    tmp.replace(path)
    runtime.write_card_json({**card, "onnx_opset": ONNX_OPSET, "exported_with": f"torch {torch.__version__}"}, path)
    return path


def main(argv: list[str]) -> int:
    """Export the ONNX file and its card beside a checkpoint (default: the shipped one)."""
    from nlrp_repl.perception.segmenters import CHECKPOINT

    checkpoint = Path(argv[0]) if argv else CHECKPOINT
    model, card = load(checkpoint)
    out = export_onnx(model, card, checkpoint.with_suffix(".onnx"))
    print(f"wrote {out} and {runtime.card_path(out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
