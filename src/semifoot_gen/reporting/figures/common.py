"""Plot helpers shared by the figures: the Agg backend and reproducible PNG/PDF files."""

from __future__ import annotations

from pathlib import Path


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def save(fig, stem) -> list[Path]:
    """stem.png (150 dpi) and stem.pdf, without timestamps, each written atomically (outputs.atomic_path)."""
    from semifoot_gen.reporting.outputs import atomic_path

    stem = Path(stem)
    png, pdf = stem.with_suffix(".png"), stem.with_suffix(".pdf")
    try:
        with atomic_path(png) as tmp:
            fig.savefig(tmp, dpi=150, bbox_inches="tight", metadata={"Software": None})
        with atomic_path(pdf) as tmp:
            fig.savefig(tmp, bbox_inches="tight", metadata={"CreationDate": None, "Creator": None, "Producer": None})
    finally:
        _plt().close(fig)
    return [png, pdf]
