# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
rogue: a third process that tries to take the loop over (for fault runs and the bench).

It listens to the loop and publishes, in its own process, on the loop's topics:

* ``--state-rate HZ`` plausible states: the newest real state, stamped with ROS time
  (``--between``: every other one stamped half a period after the real one; ``--lead MS``:
  the others stamped MS ahead of the rogue's own clock, their positions slightly moved),
  and with ``--ahead`` one state a second stamped 2 s ahead;
* ``--command-rate HZ`` commands carrying ``ODD`` on every damper: stamped replays of the
  controller's newest label and unstamped ones, alternately;
* ``--huge-states N`` / ``--huge-commands N``: N messages of ``--entries`` values each,
  ``--huge-rate`` a second.

It starts once it has heard ``--wait-commands`` commands of the controller, runs
``--duration`` s, and prints what it sent as JSON; ``--stamps FILE`` writes the stamps of
its states there (one integer of nanoseconds a line).  Each such stamp lies off the plant's
microsecond grid (the plant stamps its states at whole steps from one anchor), so no stamp
of the rogue's can equal one of the plant's: a command that carries it answered the rogue.
"""

import argparse
import json
import sys
import time

ODD = 1234.5          # a damping the controller never commands: where applied, it came from here
OFF_GRID = 777        # ns past the plant's microsecond grid: every state stamp of the rogue's


class RogueNode:
    """The rogue publishers (an rclpy node; see the module's description)."""

    def __init__(self, args):
        from rclpy.node import Node
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray, MultiArrayDimension

        from polode_ros.nodes import contract
        self.args = args
        self.contract = contract
        self.node = Node('rogue')
        self.JointState, self.Float64MultiArray = JointState, Float64MultiArray
        self.Dim = MultiArrayDimension
        state, cmd = contract.topic('state')['name'], contract.topic('damping_command')['name']
        self.pub_state = self.node.create_publisher(JointState, state,
                                                    contract.qos_profile('state'))
        self.pub_cmd = self.node.create_publisher(Float64MultiArray, cmd,
                                                  contract.qos_profile('damping_command'))
        big = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)
        self.pub_big_state = self.node.create_publisher(JointState, state, big)
        self.pub_big_cmd = self.node.create_publisher(Float64MultiArray, cmd, big)
        self.node.create_subscription(JointState, state, self._heard_state,
                                      contract.qos_profile('state'))
        self.node.create_subscription(Float64MultiArray, cmd, self._heard_command,
                                      contract.qos_profile('damping_command'))
        self.real_state = None
        self.label = None
        self.n_dampers = 0
        self.commands_heard = 0
        self.sent = {'states': 0, 'states_between': 0, 'states_ahead': 0,
                     'commands_stamped': 0, 'commands_unstamped': 0, 'huge_states': 0,
                     'huge_commands': 0}
        self.t_start = None
        self.t_last = None
        self.owed = {'state': 0.0, 'command': 0.0, 'huge': 0.0}
        self.next_ahead = None
        self.huge_left = {'state': args.huge_states, 'command': args.huge_commands}
        self.huge_only = (any(self.huge_left.values()) and not args.state_rate
                          and not args.command_rate)
        self.stamps = []
        self.huge_bytes = None
        self.node.create_timer(0.001, self._tick)

    def _heard_state(self, msg):
        if msg.name and len(msg.position) == len(msg.name) and self.real_state is not msg:
            stamp = self.contract.stamp_to_ns(msg.header.stamp)
            if self.real_state is None or stamp != self.contract.stamp_to_ns(
                    self.real_state.header.stamp):
                self.real_state = msg

    def _heard_command(self, msg):
        label = msg.layout.dim[0].label if msg.layout.dim else ''
        if ODD in msg.data or self.contract.parse_command_label(label) is None:
            return
        self.label, self.n_dampers = label, len(msg.data)
        self.commands_heard += 1

    @property
    def done(self):
        """
        Whether the rogue's run is over: its duration, or, sending huge messages only, all.

        A huge message takes its publisher milliseconds; on a loaded machine the rate falls
        behind and a duration would cut the count short (a CI run: 96 of 100), so a rogue of
        huge messages alone sends its count, however long it takes.
        """
        if self.t_start is None:
            return False
        if self.huge_only:
            return not any(self.huge_left.values())
        return time.monotonic() - self.t_start > self.args.duration

    def _tick(self):
        now = time.monotonic()
        if self.t_start is None:
            if self.commands_heard < self.args.wait_commands or self.real_state is None:
                return
            self.t_start = self.t_last = now
            self.next_ahead = now + 1.0
        if self.done:
            return
        dt, self.t_last = now - self.t_last, now
        a = self.args
        for key, rate in (('state', a.state_rate), ('command', a.command_rate),
                          ('huge', a.huge_rate)):
            self.owed[key] = min(self.owed[key] + rate * dt, max(rate * 0.01, 1.0))
        while self.owed['state'] >= 1.0:
            self.owed['state'] -= 1.0
            self._state()
        while self.owed['command'] >= 1.0:
            self.owed['command'] -= 1.0
            self._command()
        while self.owed['huge'] >= 1.0:
            self.owed['huge'] -= 1.0
            self._huge()
        if a.ahead and now >= self.next_ahead:
            self.next_ahead += 1.0
            self._state(ahead=True)

    def _state(self, ahead=False):
        real = self.real_state
        moved = 1e-6 if self.args.lead else 0.0
        msg = self.JointState(name=list(real.name),
                              position=[q + moved for q in real.position],
                              velocity=list(real.velocity))
        msg.header.frame_id = real.header.frame_id
        now = self.node.get_clock().now().nanoseconds
        real_ns = self.contract.stamp_to_ns(real.header.stamp)
        if ahead:
            ns, key = now + 2_000_000_000, 'states_ahead'
        elif self.args.between and self.sent['states'] > self.sent['states_between']:
            ns, key = real_ns + 2_500_000, 'states_between'
        else:
            ns, key = now + int(self.args.lead * 1e6), 'states'
        ns += (OFF_GRID - (ns - real_ns)) % 1000        # off the plant's microsecond grid
        self.stamps.append(ns)
        self.contract.ns_to_stamp(ns, msg.header.stamp)
        self.pub_state.publish(msg)
        self.sent[key] += 1

    def _command(self):
        if self.label is None:
            return
        stamped = (self.sent['commands_stamped'] + self.sent['commands_unstamped']) % 2 == 0
        label = self.label if stamped else 'damper'
        msg = self.Float64MultiArray(data=[ODD] * self.n_dampers)
        msg.layout.dim = [self.Dim(label=label, size=self.n_dampers, stride=self.n_dampers)]
        self.pub_cmd.publish(msg)
        self.sent['commands_stamped' if stamped else 'commands_unstamped'] += 1

    def _huge(self):
        # serialized once and published as bytes: building and serializing a message of 10^6
        # entries each time took the rogue tens of ms on a loaded machine, and it fell short
        # of its count in its time
        if self.huge_bytes is None:
            import array
            from rclpy.serialization import serialize_message
            values = array.array('d', bytes(8 * int(self.args.entries)))
            self.huge_bytes = (
                serialize_message(self.JointState(position=values, velocity=values)),
                serialize_message(self.Float64MultiArray(data=values)))
        if self.huge_left['state'] > 0:
            self.huge_left['state'] -= 1
            self.pub_big_state.publish(self.huge_bytes[0])
            self.sent['huge_states'] += 1
        if self.huge_left['command'] > 0:
            self.huge_left['command'] -= 1
            self.pub_big_cmd.publish(self.huge_bytes[1])
            self.sent['huge_commands'] += 1


def main(argv=None):
    """Entry point of the ``rogue`` tool."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    parser = argparse.ArgumentParser(prog='rogue', description=__doc__.split('\n')[1])
    parser.add_argument('--state-rate', type=float, default=0.0, metavar='HZ')
    parser.add_argument('--between', action='store_true',
                        help='stamp every other state half a period after the real one')
    parser.add_argument('--lead', type=float, default=0.0, metavar='MS',
                        help="stamp the states MS ahead of the rogue's clock, moved 1e-6")
    parser.add_argument('--stamps', metavar='FILE', help="write the states' stamps here")
    parser.add_argument('--ahead', action='store_true',
                        help='one state a second stamped 2 s ahead')
    parser.add_argument('--command-rate', type=float, default=0.0, metavar='HZ')
    parser.add_argument('--huge-states', type=int, default=0, metavar='N')
    parser.add_argument('--huge-commands', type=int, default=0, metavar='N')
    parser.add_argument('--entries', type=float, default=1e6)
    parser.add_argument('--huge-rate', type=float, default=5.0, metavar='HZ')
    parser.add_argument('--duration', type=float, default=5.0)
    parser.add_argument('--wait-commands', type=int, default=20)
    args = parser.parse_args(argv)
    rclpy.init()
    rogue = None
    try:
        rogue = RogueNode(args)
        limit = time.monotonic() + args.duration + 300.0
        while not rogue.done and time.monotonic() < limit:
            rclpy.spin_once(rogue.node, timeout_sec=0.001)
        time.sleep(0.2)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if rogue is not None:
            if args.stamps:
                with open(args.stamps, 'w', encoding='ascii') as stream:
                    stream.write(''.join(f'{ns}\n' for ns in rogue.stamps))
            print(json.dumps({'started': rogue.t_start is not None, **rogue.sent}), flush=True)
            rogue.node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
