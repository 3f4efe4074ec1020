# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The sensors on the wire: readings as standard messages, and back (msg_defs/contract.yaml).

The IMU is a ``sensor_msgs/Imu`` with no orientation (orientation_covariance[0] = -1), the
body's roll rate on angular_velocity.z and the specific force on linear_acceleration.x/y,
each covariance filled from the noise model (the variance per sample); a wheel
accelerometer the same with no gyroscope (angular_velocity_covariance[0] = -1); the strut
travel a ``sensor_msgs/JointState`` of the dampers' lengths.  Every message is stamped at
its sample's own time.  A failed sensor's reading (no data) goes out as the messages' own
conventions say: an Imu whose linear_acceleration_covariance[0] (and, for an IMU,
angular_velocity_covariance[0]) is -1, a JointState with its names and no positions.
"""

import math

from geometry_msgs.msg import Vector3
import numpy as np
from polode_ros.nodes import contract
from sensor_msgs.msg import Imu, JointState

KEYS = {'imu': 'imu', 'strut_travel': 'strut_travel', 'accelerometer': 'wheel_acceleration'}


def topic_key(sensor):
    """Return the contract key of ``sensor``'s topic (by its kind)."""
    return KEYS[sensor.kind]


def to_message(sensor, stamp_ns, values, variances):
    """
    Return the message of one reading of ``sensor``.

    ``values``: the reading's channels (:class:`..simulation.sensors.Sensor`); ``variances``:
    each channel's noise variance per sample; ``values`` None: the reading has no data.
    """
    if sensor.kind == 'strut_travel':
        msg = JointState(name=list(sensor.dampers),
                         position=[] if values is None else [float(v) for v in values])
    elif values is None:
        msg = Imu()
        msg.orientation_covariance[0] = -1.0
        msg.linear_acceleration_covariance[0] = -1.0
        msg.angular_velocity_covariance[0] = -1.0
    else:
        msg = Imu()
        msg.orientation_covariance[0] = -1.0
        msg.linear_acceleration = Vector3(x=float(values[0]), y=float(values[1]), z=0.0)
        msg.linear_acceleration_covariance[0] = float(variances[0])
        msg.linear_acceleration_covariance[4] = float(variances[1])
        if sensor.kind == 'imu':
            msg.angular_velocity = Vector3(x=0.0, y=0.0, z=float(values[2]))
            msg.angular_velocity_covariance[8] = float(variances[2])
        else:
            msg.angular_velocity_covariance[0] = -1.0
    msg.header.frame_id = sensor.name
    contract.ns_to_stamp(int(stamp_ns), msg.header.stamp)
    return msg


def from_message(sensor, msg):
    """
    Return (stamp_ns, values) of a message of ``sensor``, or raise ValueError saying why.

    The strut travel's names must be the sensor's dampers (any order); values may be
    non-finite (the estimator counts and refuses those); values None: the sensor reported
    no data (the conventions above).
    """
    stamp = contract.stamp_to_ns(msg.header.stamp)
    if sensor.kind == 'strut_travel':
        names = list(msg.name)
        if sorted(names) != sorted(sensor.dampers) or len(msg.position) not in (0, len(names)):
            raise ValueError(f'strut travel names {names} are not {list(sensor.dampers)}')
        if not msg.position:
            return stamp, None
        by_name = dict(zip(names, msg.position))
        return stamp, np.array([by_name[d] for d in sensor.dampers], float)
    if msg.linear_acceleration_covariance[0] == -1.0 or (
            sensor.kind == 'imu' and msg.angular_velocity_covariance[0] == -1.0):
        return stamp, None
    a = msg.linear_acceleration
    values = [a.x, a.y]
    if sensor.kind == 'imu':
        values.append(msg.angular_velocity.z)
    return stamp, np.array(values, float)


def is_finite(values):
    """Return whether every channel of a reading is a finite number."""
    return all(math.isfinite(v) for v in values)
