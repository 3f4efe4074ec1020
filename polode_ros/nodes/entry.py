# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
Entry points of ``ros2 run polode_ros plant_sim`` and ``... controller``.

The first thing each does, before numpy, numba or rclpy are imported (a second or more), is
to make SIGINT and SIGTERM ask the node to stop instead of killing the process: a stop
asked for while the node starts is carried out, cleanly, as soon as it can be
(:func:`polode_ros.nodes.ros_params.run_node`).
"""

import signal
import sys

STOP = []


def _ask_stop(signum, frame):
    STOP.append(signum)


def _early():
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _ask_stop)


def plant_sim(args=None):
    """Run the plant_sim node."""
    _early()
    from polode_ros.nodes.plant_sim import main
    return main(args, stop=STOP)


def controller(args=None):
    """Run the controller node."""
    _early()
    from polode_ros.nodes.controller import main
    return main(args, stop=STOP)


def mr_damper_driver(args=None):
    """Run the mr_damper_driver node."""
    _early()
    from polode_ros.nodes.mr_damper_driver import main
    return main(args, stop=STOP)


def state_estimator(args=None):
    """Run the state_estimator node."""
    _early()
    from polode_ros.nodes.state_estimator import main
    return main(args, stop=STOP)


if __name__ == '__main__':
    sys.exit({'plant_sim': plant_sim, 'controller': controller}[sys.argv[1]](sys.argv[2:]))
