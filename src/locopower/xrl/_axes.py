"""The one axes helper of the XRL figures (imports matplotlib only when called)."""

from __future__ import annotations


def axes_or_new(ax=None, projection: str | None = None):
    """``ax``, or the axes of a new 6.4 x 4.6 in figure."""
    import matplotlib.pyplot as plt

    if ax is not None:
        return ax
    fig = plt.figure(figsize=(6.4, 4.6))
    return fig.add_subplot(111, projection=projection)
