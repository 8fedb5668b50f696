"""Running many independent simulations: a local process pool by default, a Dask cluster on request.

- :mod:`.executor`: ``run_tasks`` maps a function over argument tuples on a local
  process pool, or on a Dask distributed scheduler given its address
  (``--scheduler tcp://HOST:PORT``), with the results in the order of the tasks;
- :mod:`.progress`: the tqdm bar (an ETA on a terminal, one line in a log);
- :mod:`.checkpoint`: results appended to a CSV as they come, so an interrupted
  sweep resumes where it stopped.
"""
