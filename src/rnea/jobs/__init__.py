"""The jobs layer: the streaming jobs behind the commands, table in, tables out.

table        the input table and the rows of a chunk, shared by every job
torques      ``rnea torques``; commands: mass-matrix, gravity, bias, tip-forces, forward,
             simulate; differentiate: ``rnea derive`` (qd, qdd from t and q)
plan         batches of files: what a task carries, and the planning; split: big files in
             parts; pool: running a batch (local processes); dask: on a Dask cluster
"""
