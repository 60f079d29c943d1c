"""The io layer: trajectory tables in, result tables out, streamed in chunks.

columns      which columns hold q, qd, qdd, ftip, t (:class:`ColumnMap`)
reader       reading CSV, CSV.gz and Parquet tables (:class:`TableReader`)
writer       writing them (:class:`TableWriter`)
outputs      atomic, all-or-nothing outputs (:class:`OutputSet`, :func:`atomic_path`)
progress     reading ahead in a thread (:class:`Prefetch`), a progress bar (:class:`Progress`)
stdio        stdout as a stream that writes all it is given (:func:`stdout_buffer`)
"""
