"""Per-notebook composition: each module holds one notebook's ``Config`` and the thin
functions its cells call. Mechanisms live in :mod:`peginhole.sim`, :mod:`peginhole.control`,
:mod:`peginhole.learn`, :mod:`peginhole.envs` and :mod:`peginhole.plotting`; no experiments
module imports another (what two notebooks share lives in those packages)."""
