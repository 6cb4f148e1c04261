"""One flight of the system: the request, the runner, the cache of runs, what a run leaves (results,
outcomes) and its figures."""
