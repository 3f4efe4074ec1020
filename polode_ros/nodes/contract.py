# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The wire contract (``msg_defs/contract.yaml``) as the nodes and tests use it."""

import functools
import importlib
import math
import os

from polode_ros import yaml_loader
from polode_ros.errors import ConfigError, PolodeError
import yaml

PACKAGE = 'polode_ros'
STAMP_TAG = ';stamp='


def contract_path(name='contract.yaml'):
    """
    Path of a msg_defs file: the source checkout's, the wheel's or the colcon share's.

    A wheel carries it inside the package (``polode_ros/share/msg_defs``, setup.py).
    """
    from importlib.resources import files
    here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    candidates = [os.path.join(here, 'msg_defs', name),
                  str(files(PACKAGE) / 'share' / 'msg_defs' / name)]
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.append(os.path.join(get_package_share_directory(PACKAGE), 'msg_defs',
                                       name))
    except Exception:   # noqa: BLE001 - not installed with colcon
        pass
    for path in candidates:
        if os.path.isfile(path):
            return path
    raise ConfigError(f'msg_defs/{name}', '<file>', 'not found in ' + ', '.join(candidates))


@functools.lru_cache(maxsize=1)
def load_contract():
    """Return the parsed contract (cached)."""
    path = contract_path()
    try:
        with open(path, encoding='utf-8') as stream:
            data = yaml_loader.load(stream)
    except yaml.YAMLError as exc:
        raise ConfigError(path, '<yaml>', 'malformed YAML: ' + str(exc).splitlines()[0]) \
            from None
    for key in ('topics', 'qos', 'frame_id'):
        if key not in data:
            raise ConfigError(path, key, 'missing')
    return data


def topic(key):
    """Look up the contract entry of a topic key (``state``, ``damping_command``, ...)."""
    return load_contract()['topics'][key]


def key_of(topic_name):
    """
    Contract key of a resolved topic name, or None.

    ``/polode/state`` and ``/car2/polode/state`` are both ``state`` (relative names under any
    namespace); ``/diagnostics`` and ``/clock`` match exactly.
    """
    for key, entry in load_contract()['topics'].items():
        name = entry['name']
        if topic_name == name if name.startswith('/') else (
                topic_name.endswith('/' + name)):
            return key
    return None


def message_class(type_name):
    """Import a message class from its ROS name, e.g. ``sensor_msgs/msg/JointState``."""
    package, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.{kind}'), name)


def qos_name(key, mode='realtime'):
    """Name of the QoS profile of a topic in a timing mode (``realtime`` or ``lockstep``)."""
    entry = topic(key)['qos']
    return entry[mode] if isinstance(entry, dict) else entry


def qos_profile(key, mode='realtime', bound_reader=False, name=None):
    """
    Build the rclpy QoSProfile of a topic's contract entry in a timing mode.

    ``bound_reader``: the profile of a node's bound input (states at the controller,
    commands at the plant), whose queue is ``bound_reader_depth`` deep.  ``name``: one of
    the contract's profiles instead of the topic's own (a node's QoS parameter).
    """
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    data = load_contract()
    spec = dict(data['qos'][name or qos_name(key, mode)])
    if bound_reader:
        spec['depth'] = int(data['bound_reader_depth'])
    return QoSProfile(
        reliability={'reliable': ReliabilityPolicy.RELIABLE,
                     'best_effort': ReliabilityPolicy.BEST_EFFORT}[spec['reliability']],
        durability={'volatile': DurabilityPolicy.VOLATILE,
                    'transient_local': DurabilityPolicy.TRANSIENT_LOCAL}[spec['durability']],
        history={'keep_last': HistoryPolicy.KEEP_LAST,
                 'keep_all': HistoryPolicy.KEEP_ALL}[spec['history']],
        depth=int(spec['depth']))


FALLBACK_LABEL = 'damper;fallback'
COMMAND_QOS = {'reliable': 'command', 'best_effort': 'command_best_effort'}


def command_qos(choice, mode='realtime'):
    """
    Name of the profile a command is written and read with.

    ``choice`` is a node's ``command_qos`` (``reliable`` or ``best_effort``); in lockstep a
    reliable command is kept deep (``lockstep``) as every other lockstep topic, so that a
    recorder loses none.
    """
    return 'lockstep' if mode == 'lockstep' and choice == 'reliable' else COMMAND_QOS[choice]


def max_message_bytes(key, size):
    """
    Largest serialized message a node takes on topic ``key`` with ``size`` entries, bytes.

    A state of ``size`` coordinates or a command of ``size`` dampers in CDR is far below
    this (names of up to 128 characters, the stamp label, alignment); a larger message
    cannot be one of the contract's and is dropped before it is deserialized.
    """
    per_entry = {'state': 3 * 8 + 136, 'damping_command': 8, 'coil_current': 8,
                 'damper_rates': 8, 'strut_travel': 8 + 136}.get(key, 0)
    return 1024 + per_entry * int(size)


# The model's known inputs on the wire: the contract key, the message field holding the
# vector, and the kind of model force it carries (Mechanism.point_forces, .frame_forces).
INPUTS = (('external_force', ('wrench', 'force'), 'point_forces'),
          ('frame_acceleration', ('accel', 'linear'), 'frame_forces'))


def model_inputs(mech):
    """
    Return [(contract key, index in the model's input vector)] of the inputs it has.

    The contract carries one point force and one frame acceleration at most.
    """
    out = []
    for key, _, kind in INPUTS:
        names = getattr(mech, kind)
        if len(names) > 1:
            raise PolodeError(f'model {mech.name}: the contract carries one force on {key}; '
                              f'it has {names}')
        if names:
            out.append((key, mech.forces.index(names[0])))
    return out


INPUT_KEYS = tuple(k for k, _, _ in INPUTS)


def state_inputs(names, effort, keys=INPUT_KEYS):
    """
    Return {key: value} of the known inputs a state carries (plant ``inputs_on`` state).

    A state may carry each of the model's known inputs as one more JointState entry, named
    by its contract key (``external_force``, ``frame_acceleration``), whose ``effort`` is the
    input's magnitude along the model's direction (N; m/s^2) and whose position and velocity
    are 0: the input of the state's own stamp, in the same message.  Entries without a
    finite effort are left out.
    """
    out = {}
    names = list(names)
    for key in keys:
        if key in names:
            k = names.index(key)
            if k < len(effort) and math.isfinite(effort[k]):
                out[key] = float(effort[k])
    return out


def input_vector(key, msg):
    """Return the geometry_msgs/Vector3 of an input message (``wrench.force``, ...)."""
    part, field = next(f for k, f, _ in INPUTS if k == key)
    return getattr(getattr(msg, part), field)


def stamped_label(prefix, stamp_ns):
    """Return ``<prefix>;stamp=<sec>.<nanosec>``: a layout label carrying a state's stamp."""
    sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
    return f'{prefix}{STAMP_TAG}{sec}.{nsec:09d}'


def command_label(stamp_ns=None, fallback=False):
    """
    Label of the command's first layout dimension, carrying the answered state's stamp.

    ``fallback``: the controller's fail-safe command (on stop, or with a stale state),
    which answers no particular state.
    """
    if fallback:
        return FALLBACK_LABEL
    if stamp_ns is None:
        return 'damper'
    return stamped_label('damper', stamp_ns)


def parse_command_label(label):
    """Stamp (ns) carried by a command label, or None when it carries none or is malformed."""
    if STAMP_TAG not in label:
        return None
    text = label.split(STAMP_TAG, 1)[1]
    sec, _, nsec = text.partition('.')
    if not (sec.isdigit() and nsec.isdigit() and len(nsec) == 9):
        return None
    return int(sec) * 1_000_000_000 + int(nsec)


def stamp_to_ns(stamp):
    """builtin_interfaces/Time -> integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def ns_to_stamp(ns, msg):
    """Fill a builtin_interfaces/Time ``msg`` from integer nanoseconds; returns it."""
    msg.sec, msg.nanosec = divmod(int(ns), 1_000_000_000)
    return msg


def markdown_topics():
    """
    Write the documentation's table of the contract's topics, then each topic's layout.

    Returns
    -------
    str
        Markdown: a table (topic, type, publisher, QoS, rate), then one section a topic
        with its fields, all from ``msg_defs/contract.yaml``.

    """
    data = load_contract()

    def qos(entry):
        q = entry.get('qos', '')
        if isinstance(q, dict):
            return ', '.join(f'{mode}: {name}' for mode, name in q.items())
        return str(q)

    def cell(text):
        return ' '.join(str(text).split()).replace('|', '\\|')

    lines = ['| topic | type | publisher | QoS | rate |', '|---|---|---|---|---|']
    for entry in data['topics'].values():
        lines.append(f"| `{entry['name']}` | {entry['type']} | {cell(entry['publisher'])} "
                     f"| {qos(entry)} | {cell(entry.get('rate', ''))} |")
    for key, entry in data['topics'].items():
        lines += ['', f"#### `{entry['name']}` ({entry['type']})", '']
        for field, text in (entry.get('layout') or {}).items():
            if isinstance(text, dict):
                text = ', '.join(f'{k}: {v}' for k, v in text.items())
            lines.append(f'- `{field}`: {cell(text)}')
    return '\n'.join(lines) + '\n'
