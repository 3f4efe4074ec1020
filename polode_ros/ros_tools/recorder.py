# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Record every contract topic into a rosbag2 file (rosbags writes the real format).

The subscriptions take the serialized CDR bytes as they arrive (``raw=True``), so what the
bag holds is exactly what was on the wire; ``ros2 bag info`` and ``ros2 bag play`` read it.
"""

import time

from polode_ros.nodes import contract
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores

# every topic of the contract, the sensors' too (a bag of an estimator's loop replays it)
RECORDED = tuple(contract.load_contract()['topics'])


STORAGE = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}


class BagRecorder:
    """
    Subscriptions on an rclpy node that write the contract topics to a rosbag2.

    The storage is MCAP by default, as ``ros2 bag record`` writes in Jazzy (``sqlite3`` is
    the option); topics are recorded under their resolved names (the node's namespace
    applied), with the contract's QoS of the timing mode (best effort hears a realtime
    state, reliable loses none of a lockstep one).

    Parameters
    ----------
    node : rclpy.node.Node
        The node to create the subscriptions on.
    path : str
        Bag folder to create (must not exist).
    topics : sequence of str
        Contract keys to record.
    depth : int
        History depth of the recorder's subscriptions (at least the contract's): a busy
        recorder queues this many messages per topic before it would lose one.
    mode : {'realtime', 'lockstep'}
        The plant's timing mode (the QoS of the contract).
    storage : {'mcap', 'sqlite3'}
        rosbag2 storage plugin.

    """

    def __init__(self, node, path, topics=RECORDED, depth=1000, mode='realtime',
                 storage='mcap'):
        self.node = node
        self.path = str(path)
        self.store = get_typestore(Stores.ROS2_JAZZY)
        self.writer = Writer(self.path, version=8, storage_plugin=STORAGE[storage])
        self.writer.open()
        self.counts = {}
        self.connections = {}
        self.subs = []
        self.keys = list(topics)
        for key in topics:
            entry = contract.topic(key)
            type_name = entry['type']
            name = node.resolve_topic_name(entry['name'])
            self.connections[name] = self.writer.add_connection(name, type_name,
                                                                typestore=self.store)
            self.counts[name] = 0
            qos = contract.qos_profile(key, mode)
            qos.depth = max(qos.depth, depth)
            self.subs.append(node.create_subscription(
                contract.message_class(type_name), name, self._callback(name), qos, raw=True))

    def _callback(self, name):
        conn = self.connections[name]

        def write(data):
            self.writer.write(conn, time.time_ns(), bytes(data))
            self.counts[name] += 1
        return write

    def close(self):
        """Close the bag; returns the message counts per topic."""
        for s in self.subs:
            self.node.destroy_subscription(s)
        self.subs = []
        self.writer.close()
        return dict(self.counts)
