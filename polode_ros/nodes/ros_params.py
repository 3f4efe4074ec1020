# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Declare a :mod:`polode_ros.params.settings` table on an rclpy node and guard its changes."""

import math

from polode_ros import yaml_loader
from polode_ros.errors import ConfigError, PolodeError
from polode_ros.params.settings import as_value, check_value, default_of, kind_of
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
import yaml


class NamesUndeclared:
    """
    Node mixin: a refused set of an undeclared parameter names it.

    rclpy (Jazzy) builds the list of undeclared names from a generator that ``any()`` has
    already consumed, so ``ros2 param set /node bogus 1`` answered "Invalid access to
    undeclared parameter(s): []".  Same check, the names kept.
    """

    def _check_undeclared_parameters(self, parameter_list):
        from rclpy.exceptions import ParameterNotDeclaredException
        names = [getattr(p, 'name', None) for p in parameter_list]
        names = [n for n in names if n is not None and n not in self._parameters]
        if names and not self._allow_undeclared_parameters:
            raise ParameterNotDeclaredException(names)
        super()._check_undeclared_parameters(parameter_list)    # its type check


def resident_kb():
    """Resident memory of this process, kB (from /proc; 0 where there is none)."""
    try:
        with open('/proc/self/status', encoding='ascii') as stream:
            return next(int(line.split()[1]) for line in stream if line.startswith('VmRSS:'))
    except (OSError, StopIteration, ValueError):
        return 0


def run_node(name, factory, args=None, stop=None):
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
    stop : list, optional
        Signals received so far (the entry point's early handler fills it); a stop asked
        for before the node is built ends the process cleanly, with code 0.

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
    dds_profiles()

    # A signal (SIGINT or SIGTERM alike) only asks the node to stop: the spin loop stops
    # between callbacks.  Raised where it lands -- inside numba's or rclpy's compiled code --
    # a KeyboardInterrupt surfaces as SystemError or RuntimeError, and the node would exit
    # without its last diagnostics.  Python's handlers rather than rclpy's, which would shut
    # the context down first.  While the node is still being built (compiling, loading) a
    # second signal stops at once.
    stop = [] if stop is None else stop
    building = [True]

    def ask_stop(signum, frame):
        if stop and building[0]:
            raise KeyboardInterrupt
        stop.append(signum)
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, ask_stop)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as err:   # noqa: BLE001 - a bad --params-file, reported as one line
        print(f'{name}: error: {str(err).splitlines()[0]}', file=sys.stderr)
        return 2
    node = None
    code = 0
    try:
        if stop:
            raise KeyboardInterrupt
        node = factory()
        building[0] = False
        # what start-up made (modules, kernels, the model) moves out of the collector's
        # generations: a full collection in the loop then walks only what the loop makes
        # (no collection first: it costs 0.13 s of every start)
        import gc
        gc.freeze()
        spin(node, stop)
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
            from polode_ros.nodes.bound_input import destroy_inputs
            destroy_inputs(node)
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def counts_text(counts):
    """
    Return a node's counts as its final log line writes them: ``key value, key value``.

    The plant ends a run with ``run finished:`` and this, the controller a stop with
    ``stopped:`` and this: the record a reader starved of the last diagnostics still has.
    """
    return ', '.join(f'{k} {v}' for k, v in counts.items())


def publish_status(node, publisher, status, values):
    """
    Publish a node's DiagnosticStatus with ``values`` as key/value pairs, stamped now.

    The node's resident memory (``rss_kb``) and fully qualified name (``node``) are added.
    """
    from diagnostic_msgs.msg import DiagnosticArray, KeyValue
    values = dict(values, rss_kb=resident_kb(), node=node.get_fully_qualified_name())
    status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
    arr = DiagnosticArray(status=[status])
    arr.header.stamp = node.get_clock().now().to_msg()
    publisher.publish(arr)


def warn_every(node, key, text, seconds=2.0):
    """
    Log ``text`` as a WARN line at most once every ``seconds`` per ``key``.

    rclpy's own ``throttle_duration_sec`` finds its caller through ``inspect`` on every
    call, throttled or not: about 0.5 ms each here, which a loop at 1 kHz that warns of
    each late step cannot afford.  This checks the clock first.
    """
    import time
    now = time.monotonic()
    last = node.__dict__.setdefault('_polode_warned', {})
    if now - last.get(key, -float('inf')) >= seconds:
        last[key] = now
        node.get_logger().warn(text)


def flush(*publishers, timeout=1.0):
    """Wait until every reliable subscriber has the publishers' messages (``timeout`` s)."""
    from rclpy.duration import Duration
    for pub in publishers:
        try:
            pub.wait_for_all_acked(Duration(seconds=timeout))
        except Exception:   # noqa: BLE001 - best effort as the node stops
            pass


def dds_profiles(environ=None):
    """
    Point Fast DDS at the package's profiles unless the user has chosen their own.

    ``msg_defs/fastdds_profiles.xml`` makes readers free each sample once taken, so a huge
    message does not keep its memory in the node (docs/faults.md: "Bounded memory").  Set before
    ``rclpy.init``; other RMW implementations ignore it.  Returns the file set, or None.
    """
    import os

    from polode_ros.nodes import contract
    env = os.environ if environ is None else environ
    if 'FASTRTPS_DEFAULT_PROFILES_FILE' in env or 'RMW_FASTRTPS_USE_QOS_FROM_XML' in env:
        return None
    try:
        path = contract.contract_path('fastdds_profiles.xml')
    except ConfigError:
        return None
    env['FASTRTPS_DEFAULT_PROFILES_FILE'] = path
    env['RMW_FASTRTPS_USE_QOS_FROM_XML'] = '1'
    return path


def rate_timer(node, timer, rate, callback, clock):
    """
    Return a timer calling ``callback`` ``rate`` times a second on ``clock`` (None at 0).

    ``timer`` is the one in place: kept if its period is right, else destroyed and replaced
    (a rate parameter changed at run time takes effect at once).
    """
    period_ns = round(1e9 / rate) if rate > 0 else None
    if timer is not None and timer.timer_period_ns == period_ns:
        return timer
    if timer is not None:
        node.destroy_timer(timer)
    return node.create_timer(1.0 / rate, callback, clock=clock) if rate > 0 else None


def report_params_files(node, table, strict, argv=None):
    """
    Say in one WARN line what the node's params files set that no polode node takes.

    Unknown parameter names in the sections that apply to this node, and sections that
    match neither polode node in its namespace (a typo such as ``controler:``, or a plain
    ``plant_sim:`` section seen by a namespaced node).  With ``strict`` the node refuses to
    start instead.  Returns the line, or None.
    """
    import sys

    from polode_ros.params.settings import params_file_problems
    problems = []
    for path in params_files(sys.argv if argv is None else argv):
        try:
            with open(path, encoding='utf-8') as stream:
                data = yaml_loader.load(stream)
        except (OSError, yaml.YAMLError):
            continue                  # refused before, by check_params_files
        problems += [f'{path}: {p}' for p in params_file_problems(
            data, node.get_fully_qualified_name(), table)]
    if not problems:
        return None
    line = '; '.join(problems)
    if strict:
        raise PolodeError(line + ' (strict_params is true)')
    node.get_logger().warn(line + ' (ignored; strict_params:=true refuses to start)')
    return line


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


def spin(node, stop=()):
    """
    Spin ``node`` until ``stop`` holds something (a signal), on the executor it asks for.

    Raises KeyboardInterrupt then, between callbacks, so the node stops the Ctrl-C way, and
    SystemExit once the node sets ``exit_code`` (a callback must not raise it: on the
    EventsExecutor an exception from a callback is logged FATAL with its traceback).
    ``executor`` ``events``: rclpy's experimental EventsExecutor (C++), driven by
    ``spin_once`` on this thread -- its ``spin()`` delivered nothing in this Jazzy build,
    busy-looped a core and ignored SIGTERM, while ``spin_once`` delivers every timer and
    message.  ``single``: rclpy's single-threaded executor.  On both, the bound inputs take
    their messages with the publisher's GID (:mod:`polode_ros.nodes.bound_input`) and drop
    another publisher's before it is deserialized.  A node without the parameter spins on
    the latter.
    """
    from rclpy.executors import SingleThreadedExecutor
    values = getattr(node, 'values', {})
    pin_cpu(values.get('cpu_affinity', -1))
    if values.get('executor', 'single') == 'events':
        from rclpy.experimental import EventsExecutor
        executor = EventsExecutor()
    else:
        executor = SingleThreadedExecutor()
    executor.add_node(node)
    realtime_priority(values.get('realtime_priority', 0))    # the executor's threads too
    try:
        while not stop:
            executor.spin_once(timeout_sec=0.1)
            code = getattr(node, 'exit_code', None)
            if code is not None:        # the node ended its run (a finite duration)
                raise SystemExit(code)
        raise KeyboardInterrupt
    finally:
        executor.shutdown()


def realtime_priority(priority):
    """
    Put every thread of this process under SCHED_FIFO at ``priority`` (0: leave them).

    Raises
    ------
    PolodeError
        If the system does not allow it (no CAP_SYS_NICE, no rtprio limit).

    """
    import os
    if priority <= 0:
        return
    try:
        for tid in os.listdir('/proc/self/task'):
            os.sched_setscheduler(int(tid), os.SCHED_FIFO, os.sched_param(priority))
    except (OSError, AttributeError) as err:
        raise PolodeError(f'realtime_priority {priority}: {err} (needs CAP_SYS_NICE or an '
                          'rtprio limit: ulimit -r)') from None


def pin_cpu(cpu):
    """
    Pin this process to CPU ``cpu`` (``cpu_affinity``; -1 leaves it as it is).

    Raises
    ------
    PolodeError
        If ``cpu`` is not one this process may run on.

    """
    import os
    if cpu < 0 or not hasattr(os, 'sched_setaffinity'):
        return
    allowed = sorted(os.sched_getaffinity(0))
    if cpu not in allowed:
        raise PolodeError(f'cpu_affinity: CPU {cpu} is not available (this process may run '
                          f'on {allowed})')
    os.sched_setaffinity(0, {cpu})


_TYPES = {'bool': 'BOOL', 'integer': 'INTEGER', 'double': 'DOUBLE', 'string': 'STRING',
          'double[]': 'DOUBLE_ARRAY', 'string[]': 'STRING_ARRAY'}


def _descriptor(p):
    text = p.description
    if p.derive is not None:
        text += f' (default: {p.default_text})'
    desc = ParameterDescriptor(description=text, read_only=p.read_only)
    if p.choices:
        desc.additional_constraints = 'one of: ' + ', '.join(p.choices)
    finite = p.low is not None and math.isfinite(p.low) and math.isfinite(p.high)
    if kind_of(p) == 'double' and finite:
        desc.floating_point_range = [FloatingPointRange(from_value=float(p.low),
                                                        to_value=float(p.high), step=0.0)]
    elif kind_of(p) == 'integer' and finite:
        desc.integer_range = [IntegerRange(from_value=int(p.low), to_value=int(p.high),
                                           step=1)]
    return desc


def declare(node, table):
    """
    Declare every parameter of ``table`` with its descriptor, in order; return the values.

    A derived default is computed from the values declared before it (the model first), so
    ``ros2 param describe`` and ``ros2 param get`` show the value in force.  An empty list
    default is declared with its type.
    """
    from rclpy.parameter import Parameter
    values = {}
    for p in table:
        try:
            default = default_of(p, values)
        except (KeyError, ValueError, TypeError) as err:
            raise PolodeError(f'parameter {p.name}: no default: {err}') from None
        desc = _descriptor(p)
        kind = getattr(Parameter.Type, _TYPES[kind_of(p)])
        if isinstance(default, list) and not default:
            node.declare_parameter(p.name, kind, desc)
            if node.get_parameter_or(p.name).type_ == Parameter.Type.NOT_SET:
                node.set_parameters([Parameter(p.name, kind, [])])
        else:
            node.declare_parameter(p.name, default, desc)
        values[p.name] = as_value(node.get_parameter(p.name).value)
        reason = check_value(p, values[p.name])
        if reason:
            raise PolodeError(f'parameter {reason}')
    return values


def guard(node, table, values, prepare, commit):
    """
    Validate parameter changes, then apply them atomically after they are set.

    The on-set callback only checks: each value against its declaration, then
    ``prepare(new_values)``, which builds what the change needs (a new controller, the
    plant's bounds) without touching the node, or raises :class:`PolodeError` (or
    ValueError) to refuse it; the reason goes back to the caller and nothing changes.  Once
    rclpy has set the parameters, the post-set callback swaps in the prepared result with
    ``commit(prepared)`` and the new values, in one step: never half-applied.
    """
    by_name = {p.name: p for p in table}
    staged = []

    def on_set(params):
        staged.clear()
        new = dict(values)
        changed = False
        for prm in params:
            if (prm.name == 'use_sim_time' and node.has_parameter('use_sim_time')
                    and bool(prm.value) != bool(node.get_parameter('use_sim_time').value)):
                # the node's clock under a running loop: a realtime pair set to simulated
                # time at run time fell from 1700 commands in 10 s to 101, then went stale
                return SetParametersResult(successful=False, reason=(
                    'use_sim_time is set at start (a params file or -p), not at run time: '
                    "the loop's stamps, timeouts and control window run on that clock"))
            p = by_name.get(prm.name)
            if p is None:
                continue
            if p.read_only:
                return SetParametersResult(successful=False,
                                           reason=f'{p.name} is read-only')
            reason = check_value(p, prm.value)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
            new[p.name] = as_value(prm.value)
            changed = True
        if not changed:
            return SetParametersResult(successful=True)
        try:
            prepared = prepare(new)
        except ConfigError as err:
            return SetParametersResult(successful=False, reason=f'{err.key}: {err.reason}')
        except (PolodeError, ValueError) as err:
            return SetParametersResult(successful=False, reason=str(err))
        staged.append((new, prepared))
        return SetParametersResult(successful=True)

    def post_set(params):
        if not staged:
            return
        new, prepared = staged.pop()
        values.update(new)
        commit(prepared)
    node.add_on_set_parameters_callback(on_set)
    node.add_post_set_parameters_callback(post_set)
