"""The ``rnea`` command line: thin click commands over the :mod:`rnea` library.

One module per command, imported on use by :mod:`rnea.cli.main`; the shared options and the
error handling are in :mod:`rnea.cli.options`.
"""
