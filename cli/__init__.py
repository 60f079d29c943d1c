"""The ``rnea`` command line: thin click commands over the :mod:`rnea` library.

Installed as the package ``rnea_cli`` (source folder ``cli/``); one module per command, the
shared options and the error handling in :mod:`rnea_cli.options`.
"""
