"""PNG figures: matplotlib without a display, and one way to save and release a figure."""

from __future__ import annotations

from pathlib import Path


def pyplot():
    """Return :mod:`matplotlib.pyplot` on the non-interactive ``Agg`` back end (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(fig, path: str | Path, *, dpi: int = 110, tight: bool = False) -> Path:
    """Lay out ``fig``, write it to ``path`` as PNG at ``dpi`` dots per inch, close it; return the path.

    ``tight=True`` keeps the figure's own layout (colour bars placed by hand)
    and crops the PNG to what is drawn instead.

    Examples
    --------
    >>> import tempfile, os
    >>> fig, ax = pyplot().subplots()
    >>> save_png(fig, os.path.join(tempfile.mkdtemp(), "a.png")).suffix
    '.png'
    """
    path = Path(path)
    if tight:
        fig.set_layout_engine("none")
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
    else:
        fig.tight_layout()
        fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
    return path


__all__ = ["pyplot", "save_png"]
