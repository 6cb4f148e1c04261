"""Monte Carlo dispersion campaigns on Dask: the spec (spec.py), the campaign with its persistence and
resume (campaign.py), and the statistics and plots (stats.py)."""
