# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Declare a :mod:`polode_ros.nodes.settings` table on an rclpy node and guard its changes."""

from polode_ros import yaml_loader
from polode_ros.errors import ConfigError, PolodeError
from polode_ros.nodes.settings import check_value
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
import yaml


def resident_kb():
    """Resident memory of this process, kB (from /proc; 0 where there is none)."""
    try:
        with open('/proc/self/status', encoding='ascii') as stream:
            return next(int(line.split()[1]) for line in stream if line.startswith('VmRSS:'))
    except (OSError, StopIteration, ValueError):
        return 0


def run_node(name, factory, args=None):
    """
    Run a node as its ``main``: start-up errors as one line (exit 2), Jazzy shutdown.

    Parameters
    ----------
    name : str
        Executable name used in error lines.
    factory : callable
        Builds the node (after ``rclpy.init``).
    args : list, optional
        Command-line arguments (``sys.argv`` by default).

    Returns
    -------
    int
        The process exit code (a node may end its run with ``SystemExit(code)``).

    """
    import sys

    import rclpy
    from rclpy.executors import ExternalShutdownException
    reason = check_params_files(sys.argv if args is None else args)
    if reason:
        print(f'{name}: error: {reason}', file=sys.stderr)
        return 2
    import signal
    import time

    from rclpy.signals import SignalHandlerOptions

    def interrupt(signum, frame):
        raise KeyboardInterrupt
    try:
        # Python's own SIGINT (and SIGTERM, alike) rather than rclpy's, which would shut the
        # context down first: the node still publishes its last diagnostics as it stops
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        signal.signal(signal.SIGTERM, interrupt)
    except Exception as err:   # noqa: BLE001 - a bad --params-file, reported as one line
        print(f'{name}: error: {str(err).splitlines()[0]}', file=sys.stderr)
        return 2
    node = None
    code = 0
    try:
        node = factory()
        spin(node)
    except SystemExit as done:
        code = int(done.code or 0)
    except (KeyboardInterrupt, ExternalShutdownException):
        final = getattr(node, 'final_report', None)
        if final is not None and rclpy.ok():
            try:
                final()
                time.sleep(0.1)        # let the last message leave before the node goes
            except Exception:   # noqa: BLE001 - stopping anyway; never a traceback here
                pass
    except ConfigError as err:
        print(f'{name}: error: {config_error_line(err, args)}', file=sys.stderr)
        code = 2
    except (PolodeError, ValueError, TypeError) as err:
        print(f'{name}: error: {err}', file=sys.stderr)
        code = 2
    except Exception as err:   # noqa: BLE001 - rclpy parameter errors and the like
        print(f'{name}: error: {type(err).__name__}: {str(err).splitlines()[0]}',
              file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def params_files(argv):
    """Return the ``--params-file`` paths of a command line."""
    argv = list(argv or [])
    return [argv[k + 1] for k, arg in enumerate(argv[:-1]) if arg == '--params-file']


def config_error_line(err, args=None):
    """
    One line for a refused configuration: file, key, reason.

    A mechanism file names itself; a node parameter is named with the parameter files of
    the command line it may have come from (or ``-p`` overrides).
    """
    import sys
    if err.source not in ('parameters', 'controller', 'controller parameters'):
        return str(err)
    files = params_files(sys.argv if args is None else args)
    source = ', '.join(files) + ' (or a -p override)' if files else 'parameters'
    return f'{source}: {err.key}: {err.reason}'


def check_params_files(argv):
    """
    Reason why a ``--params-file`` of ``argv`` cannot be read, or None.

    rcl would refuse it too, but with a C-level log line and an exception text; checking
    first gives the user one line naming the file and the problem.
    """
    argv = list(argv or [])
    for k, arg in enumerate(argv[:-1]):
        if arg == '--params-file':
            path = argv[k + 1]
            try:
                with open(path, encoding='utf-8') as stream:
                    data = yaml_loader.load(stream)
            except OSError as err:
                return f'{path}: {err.strerror}'
            except yaml.YAMLError as err:
                mark = getattr(err, 'problem_mark', None)
                where = f'line {mark.line + 1}: ' if mark is not None else ''
                return f'{path}: {where}malformed YAML ({getattr(err, "problem", err)})'
            if not isinstance(data, dict):
                return f'{path}: expected a mapping of node names to ros__parameters'
    return None


def spin(node):
    """
    Spin ``node`` on a SingleThreadedExecutor.

    (rclpy's experimental EventsExecutor was tried: in this Jazzy build it neither fired the
    nodes' timers nor delivered their subscriptions, so it is not offered.)
    """
    from rclpy.executors import SingleThreadedExecutor
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin()
    finally:
        executor.shutdown()


def declare(node, table):
    """Declare every parameter of ``table`` with its descriptor; return the values."""
    values = {}
    for p in table:
        desc = ParameterDescriptor(description=p.description, read_only=p.read_only)
        if p.choices:
            desc.additional_constraints = 'one of: ' + ', '.join(p.choices)
        if isinstance(p.default, float) and p.low is not None:
            desc.floating_point_range = [FloatingPointRange(from_value=float(p.low),
                                                            to_value=float(p.high),
                                                            step=0.0)]
        elif (isinstance(p.default, int) and not isinstance(p.default, bool)
              and p.low is not None):
            desc.integer_range = [IntegerRange(from_value=int(p.low), to_value=int(p.high),
                                               step=1)]
        node.declare_parameter(p.name, p.default, desc)
        values[p.name] = node.get_parameter(p.name).value
    for p in table:
        reason = check_value(p, values[p.name])
        if reason:
            raise PolodeError(f'parameter {reason}')
    return values


def guard(node, table, values, apply):
    """
    Install a set-parameters callback that validates, then calls ``apply(new_values)``.

    ``apply`` raises :class:`PolodeError` (or ValueError) to refuse; the reason goes back to
    the caller and the node keeps its old values.
    """
    by_name = {p.name: p for p in table}

    def callback(params):
        new = dict(values)
        for prm in params:
            p = by_name.get(prm.name)
            if p is None:
                continue
            if p.read_only:
                return SetParametersResult(successful=False,
                                           reason=f'{p.name} is read-only')
            reason = check_value(p, prm.value)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
            new[p.name] = prm.value
        try:
            apply(new)
        except ConfigError as err:
            return SetParametersResult(successful=False, reason=f'{err.key}: {err.reason}')
        except (PolodeError, ValueError) as err:
            return SetParametersResult(successful=False, reason=str(err))
        values.update(new)
        return SetParametersResult(successful=True)
    node.add_on_set_parameters_callback(callback)
