# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
A subscription bound to one publisher, whose rejections cost no deserialization.

Jazzy's rclpy (7.1) does not pass the publisher's GID to a callback (``MessageInfo`` has
the timestamps and sequence numbers only; upstream ros2/rclpy#1465 adds it later).  rcl
has it: ``rcl_take_serialized_message`` fills an ``rmw_message_info_t`` with
``publisher_gid``.  A :class:`BoundInput` takes its messages that way (ctypes, on its own
rcl subscription), so before any Python object is made it can drop a message of another
publisher (:class:`polode_ros.inputs.binding.SourceBinding`) or one larger than the
contract's messages can be.  It drains what is queued and hands the callback the newest
admitted message only: a late state or command is worth nothing once a newer one has come.

A :class:`BoundInput` is an rclpy ``Waitable`` holding that rcl subscription, not a node
subscription: every executor hands a waitable's readiness to its Python ``take_data`` --
the single- and multi-threaded executors from their wait set, the C++ EventsExecutor from
the subscription's new-message event -- while a node subscription's message is taken by
the executor itself (the EventsExecutor takes it in C++, past any Python-side take).  So
the publisher check holds on every executor alike.  Where rcl cannot be reached through
ctypes, the input takes rclpy's way, publishers are not told apart, and the node says so at
start-up in one WARN line.
"""

import ctypes
import time

from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.serialization import deserialize_message
from rclpy.type_support import check_is_valid_msg_type
from rclpy.waitable import NumberOfEntities, Waitable


TAKE_FAILED = 401          # RCL_RET_SUBSCRIPTION_TAKE_FAILED: nothing (more) to take
GID_SIZE = 16              # RMW_GID_STORAGE_SIZE in Jazzy
SMALL = 4096               # the take buffer's capacity after an oversized message
DRAIN_MAX = 256            # messages taken at most per executor turn


class _Allocator(ctypes.Structure):
    _fields_ = [('allocate', ctypes.c_void_p), ('deallocate', ctypes.c_void_p),
                ('reallocate', ctypes.c_void_p), ('zero_allocate', ctypes.c_void_p),
                ('state', ctypes.c_void_p)]


class _Bytes(ctypes.Structure):     # rcutils_uint8_array_t = rmw_serialized_message_t
    _fields_ = [('buffer', ctypes.POINTER(ctypes.c_uint8)), ('buffer_length', ctypes.c_size_t),
                ('buffer_capacity', ctypes.c_size_t), ('allocator', _Allocator)]


class _Gid(ctypes.Structure):
    _fields_ = [('implementation_identifier', ctypes.c_char_p),
                ('data', ctypes.c_uint8 * GID_SIZE)]


class _Info(ctypes.Structure):      # rmw_message_info_t (Jazzy)
    _fields_ = [('source_timestamp', ctypes.c_int64), ('received_timestamp', ctypes.c_int64),
                ('publication_sequence_number', ctypes.c_uint64),
                ('reception_sequence_number', ctypes.c_uint64), ('publisher_gid', _Gid),
                ('from_intra_process', ctypes.c_bool)]


def _loaded(name):
    """Return the path of the shared library ``name`` this process has loaded (rcl)."""
    try:
        with open('/proc/self/maps', encoding='ascii', errors='replace') as stream:
            for line in stream:
                path = line.split()[-1]
                if path.rsplit('/', 1)[-1].startswith(name):
                    return path
    except OSError:
        pass
    return name


class _Rcl:
    """rcl's serialized take with its message info, through ctypes."""

    def __init__(self):
        from rclpy.impl.implementation_singleton import rclpy_implementation  # noqa: F401
        rcl = ctypes.CDLL(_loaded('librcl.so'))
        rcutils = ctypes.CDLL(_loaded('librcutils.so'))
        rcutils.rcutils_get_default_allocator.restype = _Allocator
        self.allocator = rcutils.rcutils_get_default_allocator()
        self.init = rcutils.rcutils_uint8_array_init
        self.init.argtypes = [ctypes.POINTER(_Bytes), ctypes.c_size_t,
                              ctypes.POINTER(_Allocator)]
        self.fini = rcutils.rcutils_uint8_array_fini
        self.fini.argtypes = [ctypes.POINTER(_Bytes)]
        self.take = rcl.rcl_take_serialized_message
        self.take.argtypes = [ctypes.c_void_p, ctypes.POINTER(_Bytes), ctypes.POINTER(_Info),
                              ctypes.c_void_p]

    def buffer(self):
        """Return a fresh take buffer of ``SMALL`` bytes."""
        buf = _Bytes()
        if self.init(ctypes.byref(buf), SMALL, ctypes.byref(self.allocator)) != 0:
            raise MemoryError('rcutils_uint8_array_init failed')
        return buf


_RCL = []


def rcl_take():
    """Return the ctypes view of rcl, or None where there is none (rclpy's take then)."""
    if not _RCL:
        try:
            _RCL.append(_Rcl())
        except (OSError, AttributeError, ImportError):
            _RCL.append(None)
    return _RCL[0]


class Envelope:
    """One admitted message: its publisher, size, info and the message, deserialized lazily."""

    __slots__ = ('source', 'nbytes', 'info', '_data', '_msg', '_type')

    def __init__(self, source, nbytes, info, data=None, msg=None, msg_type=None):
        self.source, self.nbytes, self.info = source, nbytes, info
        self._data, self._msg, self._type = data, msg, msg_type

    def message(self):
        """Return the ROS message, deserialized on first use."""
        if self._msg is None:
            self._msg = deserialize_message(self._data, self._type)
            self._data = None
        return self._msg


_WARNED = []          # the start-up WARN of unknown identities, once a process


class BoundInput(Waitable):
    """
    A subscription that hands ``callback`` one :class:`Envelope` per executor turn.

    Parameters
    ----------
    node : rclpy.node.Node
        The node that owns the subscription.
    msg_type : type
        The ROS message class.
    topic : str
        Topic name (relative names resolve in the node's namespace; remaps apply).
    qos : rclpy.qos.QoSProfile
        Subscription profile.
    callback : callable
        ``callback(envelope)``.
    binding : polode_ros.inputs.binding.SourceBinding
        Which publisher is admitted; ``binding.timeout_s`` on the steady clock.
    max_bytes : int
        Largest serialized message taken; a larger one is dropped and counted.
    every : bool
        Hand the callback every admitted message of the turn, in order (a sensor's
        readings), not the newest only (a state, a command).

    """

    def __init__(self, node, msg_type, topic, qos, callback, binding, max_bytes,
                 every=False):
        self.node, self.msg_type, self.callback = node, msg_type, callback
        self.every = bool(every)
        self.binding = binding
        if binding.present is None:     # a silent publisher still on the graph is held
            binding.present = self.present
        self.max_bytes = int(max_bytes)
        self.oversize = 0          # dropped for their size
        self.superseded = 0        # admitted, but a newer one came in the same turn
        self.lost = 0              # never taken: gaps in the bound writer's sequence numbers
        self.last_seq = {}         # writer -> its last sequence number
        self.rcl = rcl_take()
        self.buf = self.handle = None
        self.handlers = []
        if self.rcl is None:
            if not _WARNED:
                _WARNED.append(True)
                node.get_logger().warning(
                    "publishers cannot be told apart here (rcl's take with the publisher's "
                    'GID is not reachable through ctypes): a second publisher on a bound '
                    'input is counted and warned of, not dropped; deploy with SROS2 '
                    'permissions')
            self.sub = node.create_subscription(
                msg_type, topic, lambda msg: callback(Envelope(None, 0, {}, msg=msg)), qos)
            return
        super().__init__(node.default_callback_group)
        qos = node._validate_qos_or_depth_parameter(qos)
        check_is_valid_msg_type(msg_type)        # loads the type support
        node.resolve_topic_name(topic)           # a bad name: rclpy's error, as for others
        with node.handle:
            self.handle = _rclpy.Subscription(node.handle, msg_type, topic,
                                              qos.get_c_qos_profile())
        self.sub = _Endpoint(self.handle)
        self.buf = self.rcl.buffer()
        self.info = _Info()
        # made once: the take is on every message's path (its cost: bench --take)
        self._take_args = (self.handle.pointer, ctypes.byref(self.buf), ctypes.byref(self.info),
                           None)
        self.index = None
        self.ready = False
        # rclpy's own subscriptions warn of a publisher offering incompatible QoS
        self.handlers = SubscriptionEventCallbacks().create_event_handlers(
            node.default_callback_group, self.handle, self.sub.topic_name)
        for waitable in (self, *self.handlers):
            node.add_waitable(waitable)
        bound_inputs(node).append(self)

    @property
    def identified(self):
        """Whether publishers are told apart (rcl's take is reachable)."""
        return self.rcl is not None

    # ------------------------------------------------------------ the Waitable interface
    def __enter__(self):
        self.handle.__enter__()

    def __exit__(self, t, v, tb):
        self.handle.__exit__(t, v, tb)

    def get_num_entities(self):
        """One subscription."""
        return NumberOfEntities(num_subs=1)

    def add_to_wait_set(self, wait_set):
        """Add the subscription to ``wait_set``."""
        self.index = wait_set.add_subscription(self.handle)

    def is_ready(self, wait_set):
        """Whether the subscription is ready in ``wait_set``."""
        if self.index is not None and wait_set.is_ready('subscription', self.index):
            self.ready = True
        return self.ready

    def take_data(self):
        """Drain the reader: the newest admitted :class:`Envelope`, or None."""
        if not self.ready:
            return None
        self.ready = False
        with self.handle:
            return self._take()

    async def execute(self, taken_data):
        """Hand an admitted message (with ``every``, each of them) to the callback."""
        if taken_data is None:
            return
        batch = taken_data if self.every else (taken_data,)
        for k, envelope in enumerate(batch):
            envelope.info['last_of_turn'] = k == len(batch) - 1    # a newer one follows?
            self.callback(envelope)

    # ------------------------------------------------------------------- the take
    def _take(self):
        newest, taken = None, []
        now = time.monotonic()
        take = self.rcl.take
        for _ in range(DRAIN_MAX):
            if take(*self._take_args) != 0:
                break
            source = bytes(self.info.publisher_gid.data)
            nbytes = int(self.buf.buffer_length)
            if not self.binding.admits(source, now):
                self._shrink_after(nbytes)
                continue
            if nbytes > self.max_bytes:
                self.oversize += 1
                self._shrink_after(nbytes)
                continue
            seq = int(self.info.publication_sequence_number)
            last = self.last_seq.pop(source, None)
            if last is not None and seq > last + 1 and source == self.binding.bound:
                self.lost += seq - last - 1
            self.last_seq[source] = seq          # the newest writers last
            if len(self.last_seq) > 16:
                self.last_seq.pop(next(iter(self.last_seq)))
            if newest is not None and not self.every:
                self.superseded += 1
            info = {'source_timestamp': self.info.source_timestamp,
                    'received_timestamp': self.info.received_timestamp,
                    'publication_sequence_number': seq,
                    'superseded': 0 if newest is None else newest.info['superseded'] + 1}
            newest = Envelope(source, nbytes, info, ctypes.string_at(self.buf.buffer, nbytes),
                              msg_type=self.msg_type)
            taken.append(newest)
        if self.every:
            return taken or None
        return newest

    def _shrink_after(self, nbytes):
        """Give back the memory a large message made the take buffer grow to."""
        if self.buf.buffer_capacity > 4 * max(self.max_bytes, SMALL):
            self.rcl.fini(ctypes.byref(self.buf))
            self.buf = self.rcl.buffer()
            self._take_args = (self._take_args[0], ctypes.byref(self.buf),
                               *self._take_args[2:])

    def release(self):
        """Forget the bound publisher (and the writers' sequence numbers): the next binds."""
        self.binding.release()
        self.last_seq.clear()

    def _publisher(self, gid):
        """Return the graph's endpoint info of publisher ``gid`` on this topic, or None."""
        for info in self.node.get_publishers_info_by_topic(self.sub.topic_name):
            if bytes(info.endpoint_gid[:len(gid)]) == gid:
                return info
        return None

    def present(self, gid):
        """Whether publisher ``gid`` is on the graph of this input's topic (None: unknown)."""
        try:
            return self._publisher(gid) is not None
        except Exception:   # noqa: BLE001 - a graph query that fails tells nothing
            return None

    def source_name(self):
        """Return the node name of the bound publisher, 'none' or 'unknown'."""
        gid = self.binding.bound
        if gid is None:
            return 'none'
        info = self._publisher(gid)
        if info is None:
            return 'unknown'
        return f'{info.node_namespace.rstrip("/")}/{info.node_name}'

    def destroy(self):
        """Remove the input from its node and release the subscription and the buffer."""
        if self.buf is None:
            return
        for waitable in (self, *self.handlers):
            self.node.remove_waitable(waitable)
        for handler in self.handlers:
            handler.destroy()
        self.handle.destroy_when_not_in_use()
        self.rcl.fini(ctypes.byref(self.buf))
        self.buf = None


class _Endpoint:
    """What the nodes ask of their subscription: its topic and how many publish on it."""

    def __init__(self, handle):
        self.handle = handle
        with handle:
            self.topic_name = handle.get_topic_name()

    def get_publisher_count(self):
        """Return the number of publishers matched on the topic."""
        with self.handle:
            return self.handle.get_publisher_count()


def bound_inputs(node):
    """Return the bound inputs of ``node`` (a list, oldest first)."""
    return node.__dict__.setdefault('_polode_bound_inputs', [])


def destroy_inputs(node, keep=()):
    """Destroy the bound inputs of ``node`` but those in ``keep`` (a lifecycle cleanup)."""
    inputs = bound_inputs(node)
    for bound in [b for b in inputs if b not in keep]:
        inputs.remove(bound)
        bound.destroy()
