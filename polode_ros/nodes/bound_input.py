# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
A subscription bound to one publisher, whose rejections cost no deserialization.

Jazzy's rclpy (7.1) does not pass the publisher's GID to a callback (``MessageInfo`` has
the timestamps and sequence numbers only; upstream ros2/rclpy#1465 adds it later).  rcl
has it: ``rcl_take_serialized_message`` fills an ``rmw_message_info_t`` with
``publisher_gid``.  A :class:`BoundInput` takes its messages that way (ctypes, on the
subscription's own rcl handle, from the executor's take step -- :class:`BoundExecutor`),
so before any Python object is made it can drop a message of another publisher
(:class:`polode_ros.inputs.binding.SourceBinding`) or one larger than the contract's
messages can be.  It drains what is queued and hands the callback the newest admitted
message only: a late state or command is worth nothing once a newer one has come.  Where
rcl cannot be reached this way it falls back to rclpy's take, and identities are unknown.
"""

import ctypes
import time

from rclpy.exceptions import InvalidHandle
from rclpy.executors import await_or_execute, SingleThreadedExecutor
from rclpy.serialization import deserialize_message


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


class BoundInput:
    """
    A subscription that hands ``callback`` one :class:`Envelope` per executor turn.

    Parameters
    ----------
    node : rclpy.node.Node
        The node that owns the subscription.
    msg_type : type
        The ROS message class.
    topic : str
        Topic name (relative names resolve in the node's namespace).
    qos : rclpy.qos.QoSProfile
        Subscription profile.
    callback : callable
        ``callback(envelope)``.
    binding : polode_ros.inputs.binding.SourceBinding
        Which publisher is admitted; ``binding.timeout_s`` on the steady clock.
    max_bytes : int
        Largest serialized message taken; a larger one is dropped and counted.

    """

    def __init__(self, node, msg_type, topic, qos, callback, binding, max_bytes):
        self.node, self.msg_type, self.callback = node, msg_type, callback
        self.binding = binding
        self.max_bytes = int(max_bytes)
        self.oversize = 0          # dropped for their size
        self.superseded = 0        # admitted, but a newer one came in the same turn
        self.lost = 0              # never taken: gaps in the bound writer's sequence numbers
        self.last_seq = {}         # writer -> its last sequence number
        self.rcl = rcl_take()
        self.sub = node.create_subscription(msg_type, topic, self._rclpy_take, qos)
        if self.rcl is not None:
            self.buf = self.rcl.buffer()
            self.info = _Info()
            self.sub.polode_take = self._take
            self.sub.polode_callback = callback
        else:
            self.buf = None

    @property
    def identified(self):
        """Whether publishers are told apart (rcl's take is reachable)."""
        return self.rcl is not None

    def _rclpy_take(self, msg, info=None):
        """Take the rclpy way (no publisher identity, no size before deserializing)."""
        env = Envelope(None, 0, info or {}, msg=msg)
        self.callback(env)

    def _take(self, sub):
        """Drain the reader: the newest admitted message, as the callback's arguments."""
        newest = None
        now = time.monotonic()
        for _ in range(DRAIN_MAX):
            ret = self.rcl.take(sub.handle.pointer, ctypes.byref(self.buf),
                                ctypes.byref(self.info), None)
            if ret != 0:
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
            if newest is not None:
                self.superseded += 1
            info = {'source_timestamp': self.info.source_timestamp,
                    'received_timestamp': self.info.received_timestamp,
                    'publication_sequence_number': seq,
                    'superseded': 0 if newest is None else newest.info['superseded'] + 1}
            newest = Envelope(source, nbytes, info, ctypes.string_at(self.buf.buffer, nbytes),
                              msg_type=self.msg_type)
        return None if newest is None else (newest,)

    def _shrink_after(self, nbytes):
        """Give back the memory a large message made the take buffer grow to."""
        if self.buf.buffer_capacity > 4 * max(self.max_bytes, SMALL):
            self.rcl.fini(ctypes.byref(self.buf))
            self.buf = self.rcl.buffer()

    def release(self):
        """Forget the bound publisher (and the writers' sequence numbers): the next binds."""
        self.binding.release()
        self.last_seq.clear()

    def source_name(self):
        """Return the node name of the bound publisher, 'none' or 'unknown'."""
        gid = self.binding.bound
        if gid is None:
            return 'none'
        for info in self.node.get_publishers_info_by_topic(self.sub.topic_name):
            if bytes(info.endpoint_gid[:len(gid)]) == gid:
                return f'{info.node_namespace.rstrip("/")}/{info.node_name}'
        return 'unknown'

    def destroy(self):
        """Release the take buffer."""
        if self.buf is not None:
            self.rcl.fini(ctypes.byref(self.buf))
            self.buf = None


class BoundExecutor(SingleThreadedExecutor):
    """A single-threaded executor that takes a :class:`BoundInput`'s messages its way."""

    def _take_subscription(self, sub):
        take = getattr(sub, 'polode_take', None)
        if take is None:
            return super()._take_subscription(sub)
        try:
            with sub.handle:
                args = take(sub)
                if args is None:
                    return None

                async def _execute():
                    await await_or_execute(sub.polode_callback, *args)
                return _execute
        except InvalidHandle:
            return None
