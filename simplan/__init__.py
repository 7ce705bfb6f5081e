"""simplan: diffusion-planned, physics-proven motions for teams of disc robots."""

__version__ = "0.1.0"
