"""The shared plotting helpers: what a reader sees beside our numbers."""
import numpy as np

from peginhole.plotting import bars_beside_paper, plt


def _legend(ax):
    leg = ax.get_legend()
    return [t.get_text() for t in leg.get_texts()] if leg else []


def test_bars_show_the_papers_values_only_where_it_gives_some():
    fig, (a, b) = plt.subplots(1, 2)
    ours = [[0.2, 0.4], [0.6, 0.8]]
    bars_beside_paper(a, ["x", "y"], ours, [None, None])
    assert _legend(a) == ["ours (95% CI)"] and len(a.patches) == 2
    assert np.allclose([p.get_height() for p in a.patches], [0.3, 0.7])  # the means over seeds
    bars_beside_paper(b, ["x", "y"], ours, [None, 0.9])
    assert _legend(b) == ["ours (95% CI)", "paper"]
    paper_bars = b.patches[2:]
    assert np.isnan(paper_bars[0].get_height()) and paper_bars[1].get_height() == 0.9
    plt.close(fig)
