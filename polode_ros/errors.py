# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Errors the package reports to its users as one clear line."""


class PolodeError(Exception):
    """Base class of every error polode_ros reports without a traceback."""


class ConfigError(PolodeError):
    """
    A configuration file, key or value that cannot be used.

    Parameters
    ----------
    source : str
        The file (or parameter set) the value came from.
    key : str
        Dotted path of the offending key, e.g. ``dampers.u_L.bounds``.
    reason : str
        What is wrong, in a few words.

    """

    def __init__(self, source, key, reason):
        self.source = str(source)
        self.key = str(key)
        self.reason = str(reason)
        super().__init__(f'{self.source}: {self.key}: {self.reason}')


class ConstraintError(PolodeError):
    """The rigid-link constraints cannot be satisfied at a requested state."""


class TaskError(PolodeError):
    """A runner's task that failed on its worker: the case, the error and what to do."""
