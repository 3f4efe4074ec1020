# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Record every contract topic into a rosbag2 file (rosbags writes the real format).

The subscriptions take the serialized CDR bytes as they arrive (``raw=True``), so what the
bag holds is exactly what was on the wire; ``ros2 bag info`` and ``ros2 bag play`` read it.
"""

import time

from polode_ros.nodes import contract
from rosbags.rosbag2 import Writer
from rosbags.typesys import get_typestore, Stores

RECORDED = ('state', 'external_force', 'applied_damping', 'damping_command', 'roll_centre',
            'diagnostics', 'clock')


class BagRecorder:
    """
    An rclpy node that writes the contract topics to a rosbag2 (sqlite3, version 8).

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

    """

    def __init__(self, node, path, topics=RECORDED, depth=1000):
        self.node = node
        self.path = str(path)
        self.store = get_typestore(Stores.ROS2_JAZZY)
        self.writer = Writer(self.path, version=8)
        self.writer.open()
        self.counts = {}
        self.connections = {}
        self.subs = []
        self.keys = list(topics)
        for key in topics:
            entry = contract.topic(key)
            name, type_name = entry['name'], entry['type']
            self.connections[name] = self.writer.add_connection(name, type_name,
                                                                typestore=self.store)
            self.counts[name] = 0
            qos = contract.qos_profile(key)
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
