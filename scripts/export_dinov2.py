#!/usr/bin/env python3
"""Export DINOv2 (the paper's frame encoder) as a TorchScript file for `features.extractor=torchscript`.

Run once on a machine with Python, PyTorch and internet access (torch.hub downloads the code and
weights from facebookresearch/dinov2), then copy the .pt file to where lotus runs:

    python3 scripts/export_dinov2.py --out dinov2_vitb14.pt            # ViT-B/14, 224 px (paper: B/14)
    lotus discover --set features.extractor=torchscript --set features.model=dinov2_vitb14.pt ...

The exported module maps a (N, 3, S, S) float batch, already resized and ImageNet-normalised by
lotus, to the normalised patch tokens (N, (S/14)^2, C). lotus averages the tokens (a real global
mean pool; the reference kept only the top-left patch by accident, `features.pooling=top_left`
reproduces that) and concatenates the agentview and eye-in-hand vectors: 2 x 768 = 1536-d for B/14.
The model is traced at one input size (--size, default 224); set features.input_size to the same.
"""
import argparse

import torch


class PatchTokens(torch.nn.Module):
    def __init__(self, model):
        super().__init__()
        self.model = model

    def forward(self, x):
        return self.model.forward_features(x)["x_norm_patchtokens"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--arch", default="dinov2_vitb14", help="torch.hub name (dinov2_vits14, dinov2_vitb14, ...)")
    ap.add_argument("--size", type=int, default=224, help="input size the model is traced at (multiple of 14)")
    ap.add_argument("--out", default="dinov2_vitb14.pt")
    a = ap.parse_args()
    if a.size % 14:
        ap.error("--size must be a multiple of 14")
    model = torch.hub.load("facebookresearch/dinov2", a.arch).eval()
    wrapped = PatchTokens(model).eval()
    example = torch.zeros(2, 3, a.size, a.size)
    with torch.no_grad():
        traced = torch.jit.trace(wrapped, example, check_trace=False)
        out = traced(example)
    traced.save(a.out)
    print(f"wrote {a.out}: {tuple(example.shape)} -> {tuple(out.shape)}; "
          f"use --set features.extractor=torchscript --set features.model={a.out} --set features.input_size={a.size}")


if __name__ == "__main__":
    main()
