"""Per-notebook composition: each module holds one notebook's ``Config`` and the thin
functions its cells call (mechanisms live in :mod:`peginhole.sim` and :mod:`peginhole.learn`)."""
